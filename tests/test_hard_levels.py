"""The harder levels: constrained corridors (``narrow``), offices, and a crowd of movers, some head-on."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim import KHEPERA3, optimal_path
from sim.generate import generate_suite
from sim.geometry import point_clearance
from sim.levels import LEVELS
from sim.narrow import NARROW, arena_passage_cm, cellular_automaton, generate_narrow, widest_passage_cm

DIAMETER = 2 * KHEPERA3.radius_cm


def test_the_widest_passage_is_the_narrowest_gap_of_the_best_way():
    blocked = np.zeros((10, 30), dtype=bool)  # 10 cm cells: a 3 m x 1 m corridor
    blocked[:, 15] = True
    blocked[4:6, 15] = False  # one 20 cm gap in a wall across it
    assert widest_passage_cm(blocked, 10.0, (20.0, 50.0), (280.0, 50.0)) == pytest.approx(20.0, abs=1.0)
    blocked[:, 8] = True
    blocked[0:3, 8] = False  # a wider gap before it does not widen the way
    assert widest_passage_cm(blocked, 10.0, (20.0, 50.0), (280.0, 50.0)) == pytest.approx(20.0, abs=1.0)
    blocked[4:6, 15] = True  # closed: no way at all
    assert widest_passage_cm(blocked, 10.0, (20.0, 50.0), (280.0, 50.0)) == 0.0
    open_corridor = np.zeros((10, 30), dtype=bool)
    assert widest_passage_cm(open_corridor, 10.0, (50.0, 50.0), (250.0, 50.0)) == pytest.approx(100.0, abs=1.0)
    assert widest_passage_cm(open_corridor, 10.0, (20.0, 50.0), (250.0, 50.0)) == pytest.approx(40.0, abs=1.0)


def test_the_automaton_blocks_crowded_cells_and_clears_lonely_ones():
    rng = np.random.default_rng(0)
    blocked = cellular_automaton(rng, 40, 80, 0.45)
    again = cellular_automaton(np.random.default_rng(0), 40, 80, 0.45)
    assert np.array_equal(blocked, again)
    assert 0.1 < blocked.mean() < 0.6
    assert not cellular_automaton(rng, 5, 5, 0.0)[1:-1, 1:-1].any()  # nothing to grow from, away from the edge
    assert cellular_automaton(rng, 5, 5, 1.0).all()


def test_a_corridor_is_seeded_solvable_and_no_wider_than_twice_the_robot():
    for seed in range(8):
        arena = generate_narrow(seed)
        assert generate_narrow(seed) == arena
        assert 430 <= arena.width <= 450 and 185 <= arena.height <= 200
        assert arena.start[0] < 20 and arena.goal[0] > arena.width - 20  # it drives the corridor's length
        assert point_clearance(arena, *arena.start[:2])[0] >= KHEPERA3.radius_cm + 10
        assert optimal_path(arena).length_cm > arena.width - 40
        assert len(arena.boxes) >= 10
        assert all(min(b.w, b.h) >= NARROW["cell"][0] for b in arena.boxes)  # whole cells
    widths = [arena_passage_cm(generate_narrow(seed), 1.0) for seed in range(8)]  # on the boxes, not the cells
    assert all(1.1 * DIAMETER - 1.0 <= w <= 2.0 * DIAMETER + 1.0 for w in widths), widths


def test_the_harder_levels_draw_through_the_benchmarks_generator():
    narrow, office = generate_suite("narrow", 2, seed=3), generate_suite("office", 2, seed=3)
    assert [a.name for a in narrow] == [f"narrow_{3 * 100_003 + i}" for i in range(2)]
    assert narrow[0].boxes == generate_narrow(3 * 100_003).boxes
    assert [a.name for a in office] == [f"office_{3 * 100_003 + i}" for i in range(2)]
    assert all(a.width == a.height == 600.0 and len(a.boxes) >= 12 for a in office)
    assert not any(LEVELS[name].trained for name in ("narrow", "office", "crowd"))


def test_a_crowd_has_eight_to_sixteen_movers_some_driving_at_the_robot():
    for arena in generate_suite("crowd", 6, seed=5):
        assert 8 <= len(arena.moving) <= 16
        assert all(4.0 <= m.speed <= KHEPERA3.v_max_cm_s for m in arena.moving)
        (sx, sy, _), (gx, gy, _) = arena.start, arena.goal
        length = math.hypot(gx - sx, gy - sy)
        head_on = [m for m in arena.moving if _off_line(m.waypoints, (sx, sy), (gx, gy)) <= 15.0 + 1e-9]
        assert len(head_on) >= round(0.25 * len(arena.moving))
        for m in head_on:  # it sets off near the goal and turns back before the start
            (ax, ay), (bx, by) = m.waypoints
            assert math.hypot(ax - gx, ay - gy) < 0.2 * length + 15.0
            assert math.hypot(bx - sx, by - sy) > m.r + KHEPERA3.radius_cm
        start = np.array([sx, sy])
        assert all(np.hypot(*(m.position(0.0) - start)) > m.r + KHEPERA3.radius_cm for m in arena.moving)


def _off_line(points, a, b) -> float:
    """The largest distance of ``points`` from the line through ``a`` and ``b``."""
    (ax, ay), (bx, by) = a, b
    length = math.hypot(bx - ax, by - ay)
    return max(abs((bx - ax) * (py - ay) - (by - ay) * (px - ax)) / length for px, py in points)


def test_the_expert_plans_on_a_finer_grid_where_its_coarse_one_misses_the_passage():
    from sim.policies import ExpertPolicy

    arena = next(a for a in (generate_narrow(seed) for seed in range(40)) if ExpertPolicy(a).cell < 2.0)
    policy = ExpertPolicy(arena)
    assert np.isfinite(policy.cost_at(*arena.start[:2])).all()
    coarse = ExpertPolicy.__new__(ExpertPolicy)
    coarse.env, coarse.robot = arena, KHEPERA3
    coarse._plan(2.0, 8.0)
    assert not np.isfinite(coarse.cost_at(*arena.start[:2])).any()  # the 2 cm grid has no way
