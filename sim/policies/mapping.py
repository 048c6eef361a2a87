"""A map the robot builds as it drives: an occupancy grid of its readings, the shortest way to the goal over
it (space not yet seen counts as free), and the waypoint that way gives.

Without a map a sensor-based navigator forgets every obstacle it has turned away from: in clutter it loops
round the same cluster, and in a cup it follows the walls it has already seen.  With one, the robot heads
for the farthest cell of its shortest known way to the goal that it can still see in straight line, and
replans as the map fills in (the free-space assumption of planners in unknown terrain).

The grid covers the arena (:func:`map_frame`): on arenas up to 320 cm, ``CELLS`` x ``CELLS`` cells of ``CELL_CM``
centred between the start and the goal; on larger ones a square over the whole arena.  Each step
every sensor's cone is cast as a few rays (:data:`RAYS_ULTRASONIC`, :data:`RAYS_INFRARED` across it) up to
its reading or :data:`RANGE_CM`: a cell a ray passes takes :data:`PASS` from its evidence, the cell where
it ends at an echo gains :data:`HIT_INFRARED`, or :data:`HIT_ULTRASONIC` times the ray's share in
:data:`ULTRASONIC_ACROSS` (an ultrasonic echo may lie anywhere across its wide cone: counted whole across it,
one echo of a post closed the gaps beside it), within ``EVIDENCE``.  A cell is occupied at :data:`OCCUPIED` or
more; a cell within ``inflate_cm`` of an occupied one is closed.  Every :data:`REPLAN_STEPS` steps, when a
cell has turned occupied or free since the last plan (or the robot has left the last search's tree), A*
searches from the goal's cell to the robot's; the waypoint is chosen each step.  Outside the grid the map
records nothing and gives no waypoint.

Moving obstacles: an ultrasonic cone sees a mover from afar and marks an arc of cells at each of its
positions, so a mover's track would stand in the map as a wall.  Once the navigator has seen a mover, a cell
only ultrasonic echoes have hit therefore counts for ``forget_steps`` after its last hit and is then forgotten
(seen again, it counts again); a cell an infrared echo has hit counts until passing rays clear it.  Walls near
the way are seen by the infrared sensors when the robot comes near, so a cup it has followed stays mapped.

A map is a :data:`MAP_HEAD` record and its grids (:class:`Grid`, read by :func:`as_map`) in the
:func:`map_size` float64 slots of a navigator's memory row that hold it.  Evidence (multiples of 0.25) and
stamps (whole steps) are exact in float32, the mask and parents are integers: 86 KB a robot at 64 cells a
side, 302 KB at 120.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..heap import pop_first, sift_up

CELL_CM = 5.0  # the cell of arenas up to MAX_CELLS * CELL_CM on a side
CELLS = 64  # cells a side on arenas up to 320 cm, where the grid is centred between the start and the goal
MAX_CELLS = 170  # cells a side at most: 8.5 m at CELL_CM; larger arenas get larger cells (24 m: 14 cm)
RANGE_CM = 100.0  # readings mapped up to this far
HIT_ULTRASONIC, HIT_INFRARED, PASS = 1.0, 3.0, 1.0
ULTRASONIC_ACROSS = (0.25, 0.5, 1.0, 0.5, 0.25)  # each ultrasonic ray's share of the hit, edge to axis to edge
RAYS_ULTRASONIC, RAYS_INFRARED = len(ULTRASONIC_ACROSS), 3
OCCUPIED = 2.0
EVIDENCE = (-5.0, 10.0)
REPLAN_STEPS = 5
LOOKAHEAD_CELLS = 40  # how far along the way a waypoint is looked for
OPEN, CLOSED, SETTLED = 0, 1, 2  # the mask's values: free, within a margin of an occupied cell, settled by A*
#: A map's head: its place and size, its clock, what the plan knows.  Its grids follow it in the row.
MAP_HEAD = np.dtype(
    [
        ("x0", "f8"),  # the grid's corner (cm)
        ("y0", "f8"),
        ("cell_cm", "f8"),  # a cell's side (cm)
        ("cells", "f8"),  # cells a side (even)
        ("steps", "f8"),  # steps recorded
        ("stale", "f8"),  # 1: a cell turned occupied or free since the last plan
        ("reached", "f8"),  # the cell the last search reached (-1: none)
        ("forget_at", "f8"),  # the step at which the plan counts an ultrasonic-only cell forgotten
    ]
)
HEAD_SIZE = MAP_HEAD.itemsize // 8  # float64 slots of the head


class Grid(NamedTuple):
    """A robot's map: ``head`` (a :data:`MAP_HEAD` record) and its grids, each flat over ``cells**2`` cells."""

    head: np.void
    distance: np.ndarray  # float64: each cell's way to the goal (cells; inf: not searched)
    evidence: np.ndarray  # float32: occupied at OCCUPIED or more, within EVIDENCE
    stamp: np.ndarray  # float32: the step of the cell's last ultrasonic hit (-1: an infrared one)
    parent: np.ndarray  # int32: the next cell toward the goal (-1: none)
    mask: np.ndarray  # int8: OPEN, CLOSED or SETTLED


def map_frame(width_cm: float, height_cm: float) -> tuple[float, float, float, float]:
    """Where the map of an arena ``width_cm`` x ``height_cm`` lies: (x0, y0, cell_cm, cells).  Up to
    ``CELLS * CELL_CM`` on a side, the default grid (x0 NaN: centred between the start and the goal at the
    first step); larger, a square over the whole arena, cells of CELL_CM up to MAX_CELLS a side, then larger."""
    side = max(width_cm, height_cm)
    if side <= CELLS * CELL_CM:
        return math.nan, math.nan, CELL_CM, float(CELLS)
    cells = min(2 * math.ceil(side / (2 * CELL_CM)), MAX_CELLS)
    cell_cm = max(CELL_CM, side / cells)
    return 0.5 * (width_cm - cells * cell_cm), 0.5 * (height_cm - cells * cell_cm), cell_cm, float(cells)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _grid_starts(n2):
    """Where in a map's slots each grid of ``n2`` cells begins: distance, evidence, stamp, parent, mask, end."""
    distance = HEAD_SIZE
    evidence = distance + n2
    stamp = evidence + n2 // 2
    parent = stamp + n2 // 2
    mask = parent + n2 // 2
    return distance, evidence, stamp, parent, mask, mask + (n2 + 7) // 8


@njit(cache=True, inline="always")
def as_map(row):
    """The :class:`Grid` held in the float64 slots ``row`` (views: writes go to the row), once placed."""
    head = row[:HEAD_SIZE].view(MAP_HEAD)[0]
    n2 = int(head.cells) ** 2
    d, e, s, p, m, end = _grid_starts(n2)
    return Grid(
        head,
        row[d:e],
        row[e:s].view(np.float32),
        row[s:p].view(np.float32),
        row[p:m].view(np.int32),
        row[m:end].view(np.int8)[:n2],
    )


def grid_view(row) -> Grid:
    """:func:`as_map` in NumPy: the placed map held in ``row`` (views), to read or set by name."""
    head = row[:HEAD_SIZE].view(MAP_HEAD)[0]
    n2 = int(head["cells"]) ** 2
    d, e, s, p, m, end = _grid_starts(n2)
    views = (row[d:e], row[e:s].view(np.float32), row[s:p].view(np.float32), row[p:m].view(np.int32))
    return Grid(head, *views, row[m:end].view(np.int8)[:n2])


@njit(cache=True)
def map_size(cells):
    """The float64 slots of a map of ``cells`` (even) cells a side: the head, then distance (float64),
    evidence and stamp (float32), parents (int32) and the mask (int8)."""
    return _grid_starts(cells * cells)[-1]


@njit(cache=True, inline="always")
def _place(grid):
    """(x0, y0, cell_cm, cells) of a :class:`Grid`, as locals: a loop that writes the grids would reload them
    from the head at every step (the head and the grids share the row)."""
    head = grid.head
    return head.x0, head.y0, head.cell_cm, int(head.cells)


@njit(cache=True, inline="always", error_model="numpy")
def _cell_at(place, x, y):
    """The grid index of world point (x, y) cm, -1 outside the grid at ``place`` (:func:`_place`)."""
    x0, y0, cell_cm, n = place
    i = int(math.floor((x - x0) / cell_cm))
    j = int(math.floor((y - y0) / cell_cm))
    if i < 0 or j < 0 or i >= n or j >= n:
        return -1
    return i * n + j


@njit(cache=True, inline="always", error_model="numpy")
def _cell(grid, x, y):
    """The grid index of world point (x, y) cm, -1 outside the grid (a :class:`Grid`)."""
    return _cell_at(_place(grid), x, y)


@njit(cache=True, inline="always", error_model="numpy")
def _centre(grid, c):
    """The world position (cm) of cell ``c``'s centre."""
    head = grid.head
    n = int(head.cells)
    return head.x0 + (c // n + 0.5) * head.cell_cm, head.y0 + (c % n + 0.5) * head.cell_cm


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def start_map(row, frame, x, y, goal_x, goal_y):
    """Place an empty grid (the row is zero) at ``frame`` (:func:`map_frame`), or when its corner is NaN
    centred between the robot at (x, y) and the goal (cm)."""
    head = row[:HEAD_SIZE].view(MAP_HEAD)[0]
    head.cell_cm, head.cells = frame[2], frame[3]
    if math.isnan(frame[0]):
        head.x0 = 0.5 * (x + goal_x) - 0.5 * CELLS * CELL_CM
        head.y0 = 0.5 * (y + goal_y) - 0.5 * CELLS * CELL_CM
    else:
        head.x0, head.y0 = frame[0], frame[1]


class MapRays(NamedTuple):
    """The rays the map casts, each (R,): ``cos``, ``sin`` of its direction in the robot frame, ``sensor`` whose
    reading it takes, ``hit`` the evidence its echo adds, ``infrared`` whether its sensor is an infrared one."""

    cos: np.ndarray
    sin: np.ndarray
    sensor: np.ndarray
    hit: np.ndarray
    infrared: np.ndarray


def map_rays(g, cones) -> MapRays:
    """:data:`RAYS_INFRARED` or :data:`RAYS_ULTRASONIC` rays across every cone of ``cones``
    (:class:`sim.policies.motion.Cones`, its ``watched`` the infrared ones) of the sensors ``g``
    (:class:`sim.policies.ranging.Ranging`)."""
    angles, sensors, hits, infrared_rays = [], [], [], []
    for s, (infrared, half) in enumerate(zip(cones.watched, cones.half)):
        n = RAYS_INFRARED if infrared else RAYS_ULTRASONIC
        heading = math.atan2(g.sin_h[s], g.cos_h[s])
        angles += list(heading + np.linspace(-half, half, n))
        sensors += [s] * n
        hits += [HIT_INFRARED] * n if infrared else [HIT_ULTRASONIC * share for share in ULTRASONIC_ACROSS]
        infrared_rays += [bool(infrared)] * n
    angles = np.array(angles)
    return MapRays(
        np.cos(angles), np.sin(angles), np.array(sensors, dtype=np.int64), np.array(hits), np.array(infrared_rays)
    )


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def record(row, g, rays, ranges, x, y, heading):
    """Add the readings ``ranges`` (S,) cm taken at pose (x, y, heading) to the evidence along ``rays``
    (:class:`MapRays`) of the sensors ``g`` (:class:`sim.policies.ranging.Ranging`); marks the plan out of
    date when a cell turns occupied or free."""
    grid = as_map(row)
    evidence, stamp, place = grid.evidence, grid.stamp, _place(grid)
    cell_cm, now, turned = place[2], grid.head.steps, False
    low, high = EVIDENCE
    ch, sh = math.cos(heading), math.sin(heading)
    for r in range(rays.cos.shape[0]):
        s = rays.sensor[r]
        reading = ranges[s]
        ux, uy = ch * rays.cos[r] - sh * rays.sin[r], sh * rays.cos[r] + ch * rays.sin[r]
        ox, oy = x + g.radius * ux, y + g.radius * uy
        t, last, reach = 0.0, -1, min(reading, RANGE_CM) - cell_cm
        while t < reach:
            c = _cell_at(place, ox + t * ux, oy + t * uy)
            if c >= 0 and c != last:
                if evidence[c] >= OCCUPIED > evidence[c] - PASS:
                    turned, stamp[c] = True, 0.0
                evidence[c] = max(evidence[c] - PASS, low)
                last = c
            t += cell_cm
        if reading < g.max_range[s] and reading < RANGE_CM:
            c = _cell_at(place, ox + reading * ux, oy + reading * uy)
            if c >= 0:
                was = evidence[c]
                evidence[c] = min(was + rays.hit[r], high)
                if rays.infrared[r]:
                    stamp[c] = -1.0
                elif stamp[c] >= 0.0:
                    stamp[c] = now
                if was < OCCUPIED <= evidence[c]:
                    turned = True
    if turned:
        grid.head.stale = 1.0


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _close(grid, inflate_cm, forget_steps):
    """Close the cells within ``inflate_cm`` of an occupied one, open the others (of a :data:`MAP` record); it
    keeps the step at which the first ultrasonic-only cell counted here will be forgotten."""
    head, evidence, closed, stamp = grid.head, grid.evidence, grid.mask, grid.stamp
    n = int(head.cells)
    reach = int(math.ceil(inflate_cm / head.cell_cm))
    reach_sq = (inflate_cm / head.cell_cm) ** 2
    closed[:] = OPEN
    now, first_forgotten = head.steps, math.inf
    for c in range(n * n):
        if evidence[c] < OCCUPIED or (stamp[c] >= 0.0 and now - stamp[c] > forget_steps):
            continue
        if stamp[c] >= 0.0:
            first_forgotten = min(first_forgotten, stamp[c] + forget_steps + 1.0)
        ci, cj = c // n, c % n
        for di in range(-reach, reach + 1):
            for dj in range(-reach, reach + 1):
                ii, jj = ci + di, cj + dj
                if di * di + dj * dj <= reach_sq and 0 <= ii < n and 0 <= jj < n:
                    closed[ii * n + jj] = CLOSED
    head.forget_at = first_forgotten


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def plan(row, x, y, goal_x, goal_y, inflate_cm, forget_steps):
    """The shortest way (8-connected, in cells) over the open cells from the goal's cell to the robot's at (x, y),
    or to the nearest open cell within two of it when the robot stands inside a closed margin: A* searched from
    the goal, so that each cell's parent is its next cell toward the goal and its distance the way from there
    (cells); the cells it settled are marked 2 in the closed mask, the cell it reached is kept in the header.
    Nothing when the robot or the goal lies off the grid.

    The queue holds each open cell once, ordered by (estimate, distance, index), so cells are settled in the
    order a heap of those tuples with stale entries skipped would give, without the stale entries."""
    grid = as_map(row)
    head, distance, closed, parent = grid.head, grid.distance, grid.mask, grid.parent
    n = int(head.cells)
    n2 = n * n
    distance[:] = math.inf
    parent[:] = -1
    head.reached = -1.0
    start, goal = _cell(grid, x, y), _cell(grid, goal_x, goal_y)
    if start < 0 or goal < 0:
        return
    _close(grid, inflate_cm, forget_steps)
    si, sj = start // n, start % n
    near = 0 if closed[start] == OPEN else 2  # how many cells off the robot's the way may end
    diagonal = math.sqrt(2.0)
    estimate = np.empty(n2)
    heap = np.empty(n2, dtype=np.int32)
    slot = np.full(n2, -1, dtype=np.int32)
    distance[goal], estimate[goal] = 0.0, 0.0
    heap[0], slot[goal], queued = goal, 0, 1
    while queued > 0:
        c = pop_first(heap, slot, estimate, distance, queued)
        queued -= 1
        closed[c] = SETTLED
        ci, cj = c // n, c % n
        if abs(ci - si) <= near and abs(cj - sj) <= near:
            head.reached = c
            return
        d = distance[c]
        for di in range(-1, 2):
            for dj in range(-1, 2):
                ii, jj = ci + di, cj + dj
                if (di == 0 and dj == 0) or ii < 0 or jj < 0 or ii >= n or jj >= n:
                    continue
                nc = ii * n + jj
                nd = d + (diagonal if di != 0 and dj != 0 else 1.0)
                if closed[nc] != CLOSED and nd < distance[nc]:
                    distance[nc], parent[nc] = nd, c
                    if closed[nc] == SETTLED:  # settled already (a rounding shorter way): never queued again
                        continue
                    a, b = abs(ii - si), abs(jj - sj)
                    estimate[nc] = nd + max(a, b) + (diagonal - 1.0) * min(a, b)
                    if slot[nc] < 0:
                        heap[queued], slot[nc] = nc, queued
                        queued += 1
                    sift_up(heap, slot, estimate, distance, slot[nc])


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def occupied_along(row, x, y, direction, start_cm, end_cm):
    """Whether a cell the evidence holds occupied lies on the segment from ``start_cm`` to ``end_cm`` out
    of (x, y) along world ``direction`` (rad), sampled every half cell; cells outside the grid are free."""
    grid = as_map(row)
    place = _place(grid)
    ux, uy = math.cos(direction), math.sin(direction)
    t = start_cm
    while t <= end_cm:
        c = _cell_at(place, x + t * ux, y + t * uy)
        if c >= 0 and grid.evidence[c] >= OCCUPIED:
            return True
        t += 0.5 * place[2]
    return False


@njit(cache=True, inline="always", error_model="numpy")
def _in_sight(grid, x0, y0, x1, y1):
    """Whether the segment from (x0, y0) to (x1, y1) (cm) crosses no closed cell (cells outside the grid are open)."""
    place = _place(grid)
    length = math.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2)
    steps = int(length / (0.5 * place[2])) + 1
    for k in range(steps + 1):
        t = k / steps
        c = _cell_at(place, x0 + t * (x1 - x0), y0 + t * (y1 - y0))
        if c >= 0 and grid.mask[c] == CLOSED:
            return False
    return True


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def waypoint(row, x, y, goal_x, goal_y):
    """Where to head from (x, y) cm: ``(wx, wy, rest)``, the farthest cell of the planned way still in sight
    (at most :data:`LOOKAHEAD_CELLS` along) and the way from it to the goal (cm); NaN when the goal is in sight,
    the robot is off the grid or the map knows no way from its cell."""
    grid = as_map(row)
    c = _cell(grid, x, y)
    if c >= 0 and grid.mask[c] != SETTLED:  # the robot's cell not on the search's tree: where it ended
        c = int(grid.head.reached)
    if c < 0 or _in_sight(grid, x, y, goal_x, goal_y):
        return math.nan, math.nan, math.nan
    wx, wy = _centre(grid, c)
    target = c
    for _ in range(LOOKAHEAD_CELLS):
        if grid.parent[c] < 0:
            break
        c = grid.parent[c]
        cx, cy = _centre(grid, c)
        if not _in_sight(grid, x, y, cx, cy):
            break
        wx, wy, target = cx, cy, c
    return wx, wy, grid.distance[target] * grid.head.cell_cm


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def map_waypoint(row, g, rays, ranges, x, y, heading, goal_x, goal_y, inflate_cm, forget_steps):
    """One step of the map (module docstring): record the readings (``rays``: :class:`MapRays`), replan when
    due, and return the waypoint as :func:`waypoint` does.  ``forget_steps``: how long an occupied cell only
    ultrasonic echoes have hit counts after its last hit."""
    record(row, g, rays, ranges, x, y, heading)
    grid = as_map(row)
    head = grid.head
    if replan_due(grid, x, y):
        plan(row, x, y, goal_x, goal_y, inflate_cm, forget_steps)
        head.stale = 0.0
    head.steps += 1.0
    return waypoint(row, x, y, goal_x, goal_y)


@njit(cache=True, inline="always", error_model="numpy")
def replan_due(grid, x, y):
    """Whether the map (a :class:`Grid`, the robot at (x, y) cm) plans this step: every REPLAN_STEPS steps, when
    a cell has turned occupied or free, an ultrasonic-only cell is to be forgotten, or the robot has left the
    last search's tree."""
    head = grid.head
    if head.steps % REPLAN_STEPS != 0.0:
        return False
    here = _cell(grid, x, y)
    stale = head.stale > 0.0 or head.steps >= head.forget_at
    return stale or (here >= 0 and grid.mask[here] != SETTLED)
