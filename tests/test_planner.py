"""optimal_path on known answers, and its path never touches an obstacle."""

import math
from pathlib import Path

import numpy as np
import pytest

from sim import KHEPERA3, ArenaError, optimal_path, parse_arena
from sim.geometry import static_clearances

R = KHEPERA3.radius_cm


def arena(obstacles=(), start=(20, 50), goal=(180, 50), size=(200, 100), goal_radius=5):
    return parse_arena(
        {
            "name": "p",
            "arena": {"width": size[0], "height": size[1]},
            "start": {"x": start[0], "y": start[1]},
            "goal": {"x": goal[0], "y": goal[1], "radius": goal_radius},
            "obstacles": list(obstacles),
        }
    )


def test_empty_arena_is_a_straight_line():
    p = optimal_path(arena(start=(20, 20), goal=(170, 80)))
    assert p.length_cm == pytest.approx(math.hypot(150, 60), rel=1e-12)
    assert len(p.points) == 2


@pytest.mark.parametrize("r", [5.0, 20.0, 30.0])
def test_one_circle_in_the_way_is_tangent_plus_arc(r):
    p = optimal_path(arena([{"type": "circle", "x": 100, "y": 50, "r": r}]))
    rho, d = r + R, 80.0
    exact = 2 * math.sqrt(d * d - rho * rho) + rho * (math.pi - 2 * math.acos(rho / d))
    assert exact <= p.length_cm <= exact * 1.01
    print(f"r={r}: planner {p.length_cm:.3f} cm, exact {exact:.3f} cm (+{100 * (p.length_cm / exact - 1):.2f} %)")


def sample(points, step=0.25):
    out = [points[0]]
    for a, b in zip(points[:-1], points[1:]):
        n = max(1, int(np.hypot(*(b - a)) / step))
        out.extend(a + (b - a) * t for t in np.linspace(0, 1, n + 1)[1:])
    return np.array(out)


def test_the_path_keeps_the_robot_clear_of_every_obstacle():
    obstacles = [
        {"type": "circle", "x": 70, "y": 45, "r": 12},
        {"type": "box", "x": 120, "y": 60, "w": 30, "h": 15, "angle_deg": 30},
        {"type": "wall", "from": [150, 0], "to": [150, 55], "thickness": 3},
    ]
    a = arena(obstacles)
    p = optimal_path(a)
    pts = sample(p.points)
    d = static_clearances(a, pts[:, 0], pts[:, 1])
    nearest = np.minimum(d["walls"], np.minimum(d["circles"].min(-1), d["boxes"].min(-1)))
    assert nearest.min() >= R - 1e-6
    assert p.length_cm > 160 and np.allclose(p.points[0], (20, 50)) and np.allclose(p.points[-1], (180, 50))


def test_goal_on_the_platform_edge_is_reached_within_its_radius():
    a = arena(start=(50, 50), goal=(197, 50), goal_radius=5)  # 3 cm from the wall: the centre cannot get there
    p = optimal_path(a)
    assert np.allclose(p.points[-1], (200 - R, 50), atol=1e-6)
    with pytest.raises(ArenaError, match="not reachable"):
        optimal_path(arena(start=(50, 50), goal=(199, 50), goal_radius=2))


def test_robot_radius_matters():
    walls = [
        {"type": "wall", "from": [100, 0], "to": [100, 44], "thickness": 2},
        {"type": "wall", "from": [100, 56], "to": [100, 100], "thickness": 2},
    ]
    assert optimal_path(arena(walls), robot_radius_cm=4.0).length_cm == pytest.approx(160, rel=1e-3)
    with pytest.raises(ArenaError, match="not reachable"):
        optimal_path(arena(walls), robot_radius_cm=6.5)


def test_a_validation_pool_of_arenas_is_planned_once():
    # a tuning validates every seed on the same 500 arenas: each one's path is planned once, not per validation
    from sim.planner import _optimal_path_cached

    pool = [arena(start=(20, 10 + 0.1 * i)) for i in range(600)]
    lengths = [optimal_path(a).length_cm for a in pool]
    misses = _optimal_path_cached.cache_info().misses
    assert [optimal_path(a).length_cm for a in pool] == lengths
    assert _optimal_path_cached.cache_info().misses == misses


def _full_visibility_length(arena, radius):
    """The shortest path over every visible pair of free-space vertices (no tangent pruning)."""
    import networkx as nx
    import shapely

    from sim.planner import _EPS, free_space

    free = free_space(arena, radius)
    polys = list(free.geoms) if hasattr(free, "geoms") else [free]
    rings = [np.asarray(r.coords)[:-1] for p in polys for r in [p.exterior, *p.interiors]]
    nodes = np.vstack([arena.start[:2], arena.goal[:2], *rings])
    i, j = np.triu_indices(len(nodes), k=1)
    slack = free.buffer(_EPS)
    visible = shapely.covers(slack, shapely.linestrings(np.stack([nodes[i], nodes[j]], axis=1)))
    graph = nx.Graph()
    lengths = np.hypot(*(nodes[i] - nodes[j]).T)
    graph.add_weighted_edges_from(zip(i[visible].tolist(), j[visible].tolist(), lengths[visible].tolist()))
    return nx.dijkstra_path_length(graph, 0, 1)


@pytest.mark.parametrize("level", ["dense", "cluttered", "trap"])
def test_pruning_to_tangent_pairs_keeps_the_shortest_path(level):
    from sim.generate import generate_suite

    for arena in generate_suite(level, 4, seed=7):  # goals in free space: the reference plans to the centre
        assert optimal_path(arena).length_cm == _full_visibility_length(arena, KHEPERA3.radius_cm)


def _least_clearance(arena, points):
    """The least clearance (cm) of points every 0.25 cm along a path."""
    pts = sample(points)
    d = static_clearances(arena, pts[:, 0], pts[:, 1])
    return min(d["walls"].min(), d["circles"].min(initial=np.inf), d["boxes"].min(initial=np.inf))


@pytest.mark.parametrize("level", ["dense", "trap", "office"])
def test_the_grid_path_is_clear_and_within_a_few_per_cent_of_the_visibility_graph(level):
    from sim.generate import generate_suite
    from sim.planner import grid_path

    ratios = []
    for a in generate_suite(level, 6, seed=11):
        exact, grid = optimal_path(a), grid_path(a, R)
        ratios.append(grid.length_cm / exact.length_cm)
        assert _least_clearance(a, grid.points) >= R - 1e-6
        np.testing.assert_array_equal(grid.points[0], a.start[:2])
    assert 0.995 < min(ratios) and max(ratios) < 1.08 and np.median(ratios) < 1.015


def test_a_floor_of_thousands_of_boxes_is_planned_on_the_grid():
    from sim import load_env
    from sim.planner import grid_path

    floor = load_env(Path(__file__).parents[1] / "conf" / "env" / "floor_1.yaml", check_reachable=False)
    path = optimal_path(floor)  # its free space has too many vertices for the visibility graph
    assert path.length_cm == grid_path(floor, R).length_cm
    straight = math.dist(floor.start[:2], floor.goal[:2])
    assert straight <= path.length_cm < 1.5 * straight
    assert _least_clearance(floor, path.points) >= R - 1e-6
