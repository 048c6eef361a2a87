"""The shortest collision-free path on the static map (shapely + networkx).

Obstacles are inflated by the robot's radius with *circumscribed* polygons
(every chord of an inflated arc lies outside the true arc), so a path along
the polygon never cuts a true obstacle; the walls move in by the radius.  The
shortest path in the plane among polygons runs through their vertices: a
visibility graph over start, goal and the free space's vertices, searched by
Dijkstra.  Only pairs whose line is tangent at both vertices are tested for
visibility (a shortest path bends only around an obstacle, so its edges are
such pairs): the same path as the full graph, from a few per cent of the tests.
Polygon paths are a little longer than the true shortest path (about 0.3 % along an arc with 32-gons).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import Point
from shapely.geometry import box as shapely_box
from shapely.ops import nearest_points, unary_union

from .arena import Arena, ArenaError, box_polygon
from .geometry import point_clearance
from .grid_planner import free_cells, grid_cell_cm, lazy_theta_star
from .robot import KHEPERA3

QUAD_SEGS = 8  # segments per quarter circle in the inflated shapes
_EPS = 1e-7  # cm: free space grown by this much for the visibility tests (floating-point slack)
_SIDE_TOLERANCE = 1e-9  # sine of the angle under which a neighbour counts as on the line
#: above this many static obstacles, or free-space vertices, the path comes from ``sim.grid_planner``:
#: the visibility graph's pairs of vertices would take gigabytes.
VISIBILITY_MAX = 2000


@dataclass(frozen=True)
class Path:
    """Shortest path: ``length_cm`` and its ``points`` (K, 2) cm, start to goal."""

    length_cm: float
    points: np.ndarray


def inflated_obstacles(arena: Arena, radius_cm: float):
    """Static obstacles grown by ``radius_cm`` (circumscribed), as one shapely geometry."""
    grow = 1.0 / math.cos(math.pi / (4 * QUAD_SEGS))
    shapes = [Point(c.x, c.y).buffer((c.r + radius_cm) * grow, quad_segs=QUAD_SEGS) for c in arena.circles]
    shapes += [box_polygon(b).buffer(radius_cm * grow, quad_segs=QUAD_SEGS) for b in arena.boxes]
    return unary_union(shapes) if shapes else shapely.Polygon()


def free_space(arena: Arena, radius_cm: float):
    """Where the robot's centre may be: the walls moved in by the radius, minus inflated obstacles."""
    inner = shapely_box(radius_cm, radius_cm, arena.width - radius_cm, arena.height - radius_cm)
    return inner.difference(inflated_obstacles(arena, radius_cm))


def _vertices(geom) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The vertices of ``geom``'s rings, each (V, 2) cm: the points, and each one's two neighbours on its ring."""
    polys = list(geom.geoms) if hasattr(geom, "geoms") else [geom]
    rings = []
    for poly in polys:
        if poly.is_empty or poly.geom_type != "Polygon":
            continue
        rings += [np.asarray(ring.coords)[:-1] for ring in [poly.exterior, *poly.interiors]]
    if not rings:
        return np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2))
    return (
        np.vstack(rings),
        np.vstack([np.roll(r, 1, axis=0) for r in rings]),
        np.vstack([np.roll(r, -1, axis=0) for r in rings]),
    )


def _tangent_at(points, before, after, towards) -> np.ndarray:
    """Whether the line from each point to ``towards`` has the point's two ring neighbours on one side
    (or on it): a shortest path bends only at such vertices, so no other pair can be one of its edges."""
    direction = towards - points

    def side(of):  # the z of direction x (of - points)
        return direction[:, 0] * (of[:, 1] - points[:, 1]) - direction[:, 1] * (of[:, 0] - points[:, 0])

    side_before, side_after = side(before), side(after)
    slack = _SIDE_TOLERANCE * np.hypot(*direction.T) * (np.hypot(*(before - points).T) + np.hypot(*(after - points).T))
    return ~(((side_before > slack) & (side_after < -slack)) | ((side_before < -slack) & (side_after > slack)))


def optimal_path(arena: Arena, *, robot_radius_cm: float | None = None) -> Path:
    """Shortest collision-free path from the start to the goal for a robot of this radius.

    The target is the goal's centre, or, where that is closer to an obstacle
    than the radius (a goal on the platform's edge), the nearest free point
    within the goal's radius.  On arenas with more than VISIBILITY_MAX static
    obstacles or free-space vertices (large occupancy-grid maps), the
    any-angle grid path of :func:`grid_path` instead.

    Raises
    ------
    ArenaError
        When no collision-free path reaches the goal.
    """
    radius = KHEPERA3.radius_cm if robot_radius_cm is None else float(robot_radius_cm)
    return _optimal_path_cached(arena, radius)


# Larger than any set of arenas one job drives (the benchmark's five levels, a tuning's training and
# validation pools): with 256, every validation of a 500-arena pool planned all its paths again.
@lru_cache(maxsize=8192)
def _optimal_path_cached(arena: Arena, radius: float) -> Path:
    if len(arena.boxes) + len(arena.circles) > VISIBILITY_MAX:
        return grid_path(arena, radius)
    free = free_space(arena, radius)
    if len(_vertices(free)[0]) > VISIBILITY_MAX:
        return grid_path(arena, radius)
    start = Point(arena.start[:2])
    goal = Point(arena.goal[:2])
    slack = free.buffer(_EPS)
    if not slack.covers(start):
        raise ArenaError(f"{arena.source}: start is not in free space for a robot of radius {radius:g} cm")
    if not slack.covers(goal):
        nearest = nearest_points(free, goal)[0]
        if nearest.distance(goal) > arena.goal[2]:
            raise ArenaError(
                f"{arena.source}: goal not reachable by a robot of radius {radius:g} cm "
                f"(the nearest free point is {nearest.distance(goal):.1f} cm from it)"
            )
        goal = nearest
    ends = np.array([[start.x, start.y], [goal.x, goal.y]])
    points, before, after = _vertices(free)
    nodes = np.vstack([ends, points])
    before, after = np.vstack([ends, before]), np.vstack([ends, after])  # start and goal: no neighbours
    i, j = np.triu_indices(len(nodes), k=1)
    tangent = _tangent_at(nodes[i], before[i], after[i], nodes[j]) & _tangent_at(
        nodes[j], before[j], after[j], nodes[i]
    )
    i, j = i[tangent], j[tangent]
    segments = shapely.linestrings(np.stack([nodes[i], nodes[j]], axis=1))
    shapely.prepare(slack)
    visible = shapely.covers(slack, segments)
    graph = nx.Graph()
    lengths = np.hypot(*(nodes[i] - nodes[j]).T)
    graph.add_weighted_edges_from(zip(i[visible].tolist(), j[visible].tolist(), lengths[visible].tolist()))
    try:
        length, route = nx.single_source_dijkstra(graph, 0, 1)
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        raise ArenaError(
            f"{arena.source}: goal not reachable by a robot of radius {radius:g} cm (no collision-free path)"
        ) from None
    return Path(float(length), nodes[route])


def solvable(arena: Arena, margin_cm: float) -> bool:
    """Whether start and goal keep ``margin_cm`` clear of every obstacle and the planner finds a way."""
    (sx, sy, _), (gx, gy, _) = arena.start, arena.goal
    if point_clearance(arena, sx, sy)[0] < margin_cm or point_clearance(arena, gx, gy)[0] < margin_cm:
        return False
    try:
        optimal_path(arena)
    except ArenaError:
        return False
    return True


def grid_path(arena: Arena, radius_cm: float) -> Path:
    """A short collision-free path by Lazy Theta* on the robot's free cells (``sim.grid_planner``); at most a
    few per cent longer than the shortest.  The start's and the goal's own cells count as free when the points
    themselves keep the radius clear; a goal nearer an obstacle is moved to the nearest free cell centre
    within its radius.  ArenaError when the start is blocked or no path reaches the goal."""
    cell = grid_cell_cm(arena.width, arena.height)
    free = _free_cells(arena.width, arena.height, arena.circles, arena.boxes, radius_cm).copy()
    rows, columns = free.shape

    def cell_of(x, y):
        return min(int(y / cell), rows - 1), min(int(x / cell), columns - 1)

    start, goal = np.array(arena.start[:2]), np.array(arena.goal[:2])
    if point_clearance(arena, *start)[0] < radius_cm:
        raise ArenaError(f"{arena.source}: start is not in free space for a robot of radius {radius_cm:g} cm")
    free[cell_of(*start)] = True
    if point_clearance(arena, *goal)[0] >= radius_cm:
        free[cell_of(*goal)] = True
    else:
        goal = _nearest_free_centre(free, cell, goal, arena.goal[2])
        if goal is None:
            raise ArenaError(f"{arena.source}: goal not reachable by a robot of radius {radius_cm:g} cm")
    (si, sj), (gi, gj) = cell_of(*start), cell_of(*goal)
    cells = lazy_theta_star(free, si * columns + sj, gi * columns + gj)
    if len(cells) == 0:
        raise ArenaError(
            f"{arena.source}: goal not reachable by a robot of radius {radius_cm:g} cm (no collision-free path)"
        )
    centres = np.column_stack([(cells % columns + 0.5) * cell, (cells // columns + 0.5) * cell])
    points = np.vstack([start, centres[1:-1], goal]) if len(cells) > 1 else np.vstack([start, goal])
    return Path(float(np.hypot(*np.diff(points, axis=0).T).sum()), points)


@lru_cache(maxsize=4)  # the start / goal pairs of one map share it
def _free_cells(width: float, height: float, circles: tuple, boxes: tuple, radius_cm: float) -> np.ndarray:
    from .kinematic import KinematicWorld

    arena = Arena("free", width, height, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), circles, boxes)
    cell = grid_cell_cm(width, height)
    columns, rows = math.ceil(width / cell), math.ceil(height / cell)
    return free_cells(KinematicWorld([arena]).packed, radius_cm, cell, rows, columns)


def _nearest_free_centre(free: np.ndarray, cell: float, goal: np.ndarray, within_cm: float):
    """The free cell centre nearest ``goal`` and within ``within_cm`` of it (cm), or None."""
    rows, columns = free.shape
    reach = int(math.ceil(within_cm / cell)) + 1
    gi, gj = int(goal[1] / cell), int(goal[0] / cell)
    i, j = np.mgrid[max(gi - reach, 0) : min(gi + reach + 1, rows), max(gj - reach, 0) : min(gj + reach + 1, columns)]
    centres = np.stack([(j + 0.5) * cell, (i + 0.5) * cell], axis=-1)
    distance = np.where(free[i, j], np.hypot(*(centres - goal).transpose(2, 0, 1)), np.inf)
    k = np.unravel_index(np.argmin(distance), distance.shape)
    return centres[k] if distance[k] <= within_cm else None
