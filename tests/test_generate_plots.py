import numpy as np
import pytest
from matplotlib.figure import Figure

from sim import KHEPERA3, ArenaError, optimal_path, parse_arena, run_episode
from sim.generate import generate_env, generate_suite
from sim.geometry import point_clearance
from sim.plots import plot_episodes


@pytest.mark.parametrize(
    "level, lo, hi",
    [("sparse", 3, 5)]
    + [
        pytest.param(*case, marks=pytest.mark.slow)
        for case in [("dense", 8, 12), ("cluttered", 8, 24), ("trap", 5, 7), ("moving", 8, 12)]
    ],
)
def test_generated_arenas_are_seeded_solvable_and_of_their_level(level, lo, hi):
    suite = generate_suite(level, 10, seed=7)
    again = generate_suite(level, 10, seed=7)
    assert [a.circles + a.boxes for a in suite] == [a.circles + a.boxes for a in again]
    assert [a.start for a in suite] == [a.start for a in again]
    other = generate_suite(level, 10, seed=8)
    assert [a.start for a in suite] != [a.start for a in other]
    for a in suite:
        assert lo <= len(a.circles) + len(a.boxes) <= hi
        assert optimal_path(a).length_cm > 100  # opposite corners' regions
        assert point_clearance(a, *a.start[:2])[0] >= KHEPERA3.radius_cm + 10


@pytest.mark.slow
def test_the_levels_draw_their_own_shapes():
    thin = [b for a in generate_suite("cluttered", 10, seed=7) for b in a.boxes if b.h == 3.0]
    assert len(thin) >= 10  # thin walls and the arms of L-shapes
    assert all(2 <= len(a.moving) <= 4 for a in generate_suite("moving", 10, seed=7))
    assert not any(a.moving for a in generate_suite("cluttered", 5, seed=7) + generate_suite("trap", 5, seed=7))


def test_a_trap_puts_a_cup_across_the_straight_way_to_the_goal():
    """The cup's bottom crosses the segment from start to goal, its opening faces the start, and the way around
    is longer than the straight line."""
    from shapely.geometry import LineString, Polygon

    from sim.plots import box_corners

    for a in generate_suite("trap", 10, seed=7):
        bottom, side_a, side_b = a.boxes[-3:]
        straight = LineString([a.start[:2], a.goal[:2]])
        assert Polygon(box_corners(bottom)).intersects(straight)
        assert not any(Polygon(box_corners(side)).intersects(straight) for side in (side_a, side_b))
        to_start = np.subtract(a.start[:2], (bottom.x, bottom.y))
        sides = np.mean([[side_a.x, side_a.y], [side_b.x, side_b.y]], axis=0) - (bottom.x, bottom.y)
        assert to_start @ sides > 0  # the sides reach back toward the start: the opening faces it
        assert optimal_path(a).length_cm > straight.length + 10


def test_moving_obstacles_and_bad_level():
    a = generate_env(3, level="sparse", n_moving=2)
    assert len(a.moving) == 2 and all(m.mode == "pingpong" for m in a.moving)
    with pytest.raises(ValueError, match="level"):
        generate_env(0, level="medium")
    with pytest.raises(ArenaError, match="no solvable arena"):
        generate_env(0, n_static=400, max_tries=3)


def test_plot_episodes_draws_the_scene():
    a = parse_arena(
        {
            "name": "p",
            "arena": {"width": 200, "height": 100},
            "start": {"x": 20, "y": 50},
            "goal": {"x": 180, "y": 50},
            "obstacles": [
                {"type": "circle", "x": 100, "y": 50, "r": 10},
                {"type": "box", "x": 60, "y": 80, "w": 20, "h": 8, "angle_deg": 20},
            ],
            "moving": [{"r": 5, "waypoints": [[140, 10], [140, 90]], "speed": 5}],
            "figure": "Fig 0",
        }
    )
    ep = run_episode(lambda o: (12.0, 11.0), a)
    fig = plot_episodes(a, [ep, ep.trajectory], ["T1-SFLS", "Fuzzy-WDO"])
    ax = fig.axes[0]
    assert isinstance(fig, Figure) and "Fig 0" in ax.get_title()
    colours = {ln.get_label(): ln.get_color() for ln in ax.lines}
    assert colours["T1-SFLS"] == "tab:green" and colours["Fuzzy-WDO"] == "tab:red"
    assert any(label.startswith("optimal") for label in colours)
    assert len(ax.patches) >= 5  # walls, circle, box, moving circle, goal


@pytest.mark.slow
def test_the_expert_reaches_every_goal_of_50_generated_arenas():
    from sim.policies import ExpertPolicy

    suite = generate_suite("sparse", 25, seed=2) + generate_suite("dense", 25, seed=2)
    results = [run_episode(ExpertPolicy(a), a).metrics for a in suite]
    assert sum(r["reached"] for r in results) == 50
    assert sum(r["collided"] for r in results) == 0
    assert np.median([r["path_ratio"] for r in results]) < 1.15


@pytest.mark.slow
def test_the_expert_acts_well_from_other_states():
    """From random free poses and headings, not only its own path: measured 77 of 80.

    The misses are pockets where the robot, which can neither slow below
    6.7 cm/s nor turn on the spot, cannot follow the field's sharp turn."""
    from sim.policies import ExpertPolicy

    rng = np.random.default_rng(5)
    reached = total = 0
    for seed, level in ((11, "dense"), (12, "dense"), (13, "sparse"), (14, "sparse")):
        a = generate_env(seed, level=level)
        expert = ExpertPolicy(a)
        assert np.isfinite(expert.cost_at(*a.start[:2]))
        n = 0
        while n < 20:
            x, y = rng.uniform(10, 240, 2)
            if point_clearance(a, x, y)[0] < KHEPERA3.radius_cm + 12:
                continue
            n += 1
            total += 1
            reached += run_episode(expert, a, start=(x, y, rng.uniform(-np.pi, np.pi))).metrics["reached"]
    assert reached >= 0.95 * total
