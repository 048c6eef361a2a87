"""The oracle's compiled search: safe-interval A* (SIPP) over a lattice of poses, in control steps.

Written here rather than taken from a library: it is the project's subject (the ceiling of every level),
and it must run in a fraction of a second per arena.

A configuration is a lattice point ``(ox + h i, oy + h j)`` and one of the 16 lattice headings
(``HEADINGS``; the start's own heading is index 16).  Its *safe intervals* are the maximal runs of control
steps in which a robot there meets no mover; a search state is (point, heading, safe interval), reached at
its earliest step.  Moves: straight forward or backward by a few lattice units along the heading, and
turns in place between headings; waiting is implicit (a move may leave at any step of its interval).
Static clearance is read from a raster of exact clearances, exactly (``sim.raycast.clearance``) where the
raster cannot decide; movers are checked at every control step, where the simulator checks them.
"""

from __future__ import annotations

import heapq
import math

import numpy as np
from numba import njit
from numba.typed import Dict, List

from .raycast import clearance

#: Lattice headings: the 16 moves to the points at most 2 units away with coprime steps, counter-clockwise.
HEADINGS = np.array(
    [(1, 0), (2, 1), (1, 1), (1, 2), (0, 1), (-1, 2), (-1, 1), (-2, 1)]
    + [(-1, 0), (-2, -1), (-1, -1), (-1, -2), (0, -1), (1, -2), (1, -1), (2, -1)],
    dtype=np.int64,
)
HEADING_RAD = np.arctan2(HEADINGS[:, 1], HEADINGS[:, 0])
START_HEADING = 16  # the start's own heading, off the lattice
FORWARD_UNITS, BACKWARD_UNITS = (1, 2, 4, 8), (1, 2)  # lattice units per straight move
TURN_BINS = (1, -1, 2, -2, 4, -4, 8)  # heading bins per turn in place
RASTER_SLACK = math.sqrt(0.5)  # a point's distance to its nearest raster point, in raster cells
MAX_INTERVALS = 256  # safe intervals per lattice point the state key holds
GOAL_EPS_CM = 1e-6  # the goal counts as reached inside its radius less this
OCTILE = 1.0 / math.cos(math.pi / 8)  # the most an 8-connected way is longer than the straight line


def primitive_table(cell_cm: float, dt_s: float, speed_cm_s: float, turn_speed_cm_s: float, half_axle_cm: float):
    """The moves from each lattice heading, as arrays (16, P): ``kind`` (0 straight, 1 turn), ``heading``
    after it, lattice steps ``di``, ``dj``, control ``steps``, and ``wheel`` (16, P, 2) cm/s (v_r, v_l)."""
    rows = []
    for k in range(16):
        row = []
        a, b = HEADINGS[k]
        for sign, units in [(1, n) for n in FORWARD_UNITS] + [(-1, n) for n in BACKWARD_UNITS]:
            length = units * math.hypot(a, b) * cell_cm
            steps = max(1, math.ceil(length / (speed_cm_s * dt_s) - 1e-9))
            v = sign * length / (steps * dt_s)
            row.append((0, k, sign * units * a, sign * units * b, steps, v, v))
        for bins in TURN_BINS:
            k2 = (k + bins) % 16
            turn = (HEADING_RAD[k2] - HEADING_RAD[k] + math.pi) % (2 * math.pi) - math.pi
            if bins == 8:
                turn = math.pi
            steps, wheel = turn_steps(turn, dt_s, turn_speed_cm_s, half_axle_cm)
            row.append((1, k2, 0, 0, steps, wheel, -wheel))
        rows.append(row)
    table = np.array(rows, dtype=np.float64)
    kind, heading, di, dj, steps = (table[:, :, c].astype(np.int64) for c in range(5))
    return kind, heading, di, dj, steps, np.ascontiguousarray(table[:, :, 5:7])


def turn_steps(turn_rad: float, dt_s: float, turn_speed_cm_s: float, half_axle_cm: float) -> tuple[int, float]:
    """Control steps and the right wheel's speed (cm/s; the left's is its negative) of a turn in place."""
    arc = abs(turn_rad) * half_axle_cm
    if arc < 1e-12:
        return 0, 0.0
    steps = max(1, math.ceil(arc / (turn_speed_cm_s * dt_s) - 1e-9))
    return steps, turn_rad * half_axle_cm / (steps * dt_s)


@njit(cache=True, error_model="numpy")
def static_ok(x, y, threshold, raster, q, circles, n_circles, boxes, n_boxes, width, height):
    """Whether (x, y) keeps ``threshold`` cm from every static obstacle and wall: the raster of exact
    clearances (spacing ``q``) decides where it can, the exact clearance elsewhere."""
    if not (0.0 <= x <= width and 0.0 <= y <= height):
        return False
    i = min(max(int(x / q + 0.5), 0), raster.shape[0] - 1)
    j = min(max(int(y / q + 0.5), 0), raster.shape[1] - 1)
    c = raster[i, j]
    if c - RASTER_SLACK * q >= threshold:
        return True
    if c + RASTER_SLACK * q < threshold:
        return False
    return clearance(x, y, circles, n_circles, boxes, n_boxes, width, height) >= threshold


@njit(cache=True, error_model="numpy")
def movers_ok(x, y, step, movers, reach2):
    """Whether (x, y) is clear of every mover at control step ``step``: ``movers`` (S, M, 2) cm, ``reach2``
    (M,) the squared distance it must keep from each centre."""
    s = min(step, movers.shape[0] - 1)
    for m in range(movers.shape[1]):
        dx, dy = x - movers[s, m, 0], y - movers[s, m, 1]
        if dx * dx + dy * dy < reach2[m]:
            return False
    return True


@njit(cache=True, error_model="numpy")
def distance_to_goal(free, h, goal_cells):
    """Dijkstra over the 8-connected lattice (``free`` (nx, ny) bool) from ``goal_cells`` (G, 2): cm (inf where
    no way leads)."""
    nx, ny = free.shape
    dist = np.full((nx, ny), np.inf)
    heap = [(0.0, 0, 0)]
    heap.pop()
    for g in range(goal_cells.shape[0]):
        dist[goal_cells[g, 0], goal_cells[g, 1]] = 0.0
        heap.append((0.0, goal_cells[g, 0], goal_cells[g, 1]))
    heapq.heapify(heap)
    while heap:
        d, i, j = heapq.heappop(heap)
        if d > dist[i, j]:
            continue
        for di in range(-1, 2):
            for dj in range(-1, 2):
                a, b = i + di, j + dj
                if (di or dj) and 0 <= a < nx and 0 <= b < ny and free[a, b]:
                    nd = d + h * math.sqrt(di * di + dj * dj)
                    if nd < dist[a, b]:
                        dist[a, b] = nd
                        heapq.heappush(heap, (nd, a, b))
    return dist


@njit(cache=True, error_model="numpy")
def _intervals_of(cell, x, y, first, count, starts, ends, s_end, movers, reach2):
    """The safe intervals of a lattice point, computed on its first use and kept in ``starts``/``ends``."""
    if first[cell] >= 0:
        return first[cell], count[cell]
    first[cell] = len(starts)
    if movers.shape[1] == 0:  # no movers: one interval, the whole episode
        starts.append(0)
        ends.append(s_end)
        count[cell] = 1
        return first[cell], 1
    inside, n = False, 0
    for s in range(s_end + 1):
        ok = movers_ok(x, y, s, movers, reach2)
        if ok and not inside:
            starts.append(s)
            inside = True
        elif not ok and inside:
            ends.append(s - 1)
            inside = False
            n += 1
    if inside:
        ends.append(s_end)
        n += 1
    count[cell] = min(n, MAX_INTERVALS)
    return first[cell], count[cell]


@njit(cache=True, error_model="numpy")
def _motion_ok(x, y, dx, dy, steps, departure, movers, reach2):
    """Whether the points (x, y) + tau (dx, dy), tau = 1..steps, are clear of the movers at steps departure + tau."""
    for tau in range(1, steps + 1):
        if not movers_ok(x + tau * dx, y + tau * dy, departure + tau, movers, reach2):
            return False
    return True


@njit(cache=True, error_model="numpy")
def _static_path_ok(x, y, dx, dy, steps, threshold, raster, q, geometry, goal):
    """(clear of the static map at every step and half step, the first step inside the goal or -1)."""
    circles, n_circles, boxes, n_boxes, width, height = geometry
    for tau in range(1, steps + 1):
        xm, ym = x + (tau - 0.5) * dx, y + (tau - 0.5) * dy
        xt, yt = x + tau * dx, y + tau * dy
        if not static_ok(xm, ym, threshold, raster, q, circles, n_circles, boxes, n_boxes, width, height):
            return False, -1
        if not static_ok(xt, yt, threshold, raster, q, circles, n_circles, boxes, n_boxes, width, height):
            return False, -1
        if math.hypot(xt - goal[0], yt - goal[1]) <= goal[2] - GOAL_EPS_CM:
            return True, tau
    return True, -1


@njit(cache=True, error_model="numpy")
def search(start, lattice, heuristic, raster, q, geometry, threshold, movers, reach2, goal, table, start_turns, weight):
    """The plan from ``start`` = (x cm, y cm, heading rad, step, last step) on ``lattice`` = (ox, oy, h, nx, ny,
    speed cm per step, most states to expand).

    Returns (head_before, codes, departures, steps_used, expanded): per move, the heading before it, its code
    (p >= 0: column p of ``table`` = (kind, heading, di, dj, steps); -1 - k: the start's turn to heading k), its
    departure and the steps it drives (fewer where it enters the goal); empty when no plan is in time.
    """
    x0, y0, _, first_step, last_step = start
    ox, oy, h, lattice_nx, lattice_ny, step_cm, max_states = lattice
    nx, ny, s0, s_end = int(lattice_nx), int(lattice_ny), int(first_step), int(last_step)
    kind, heading, table_di, table_dj, table_steps = table
    first, count = np.full(nx * ny, -1, dtype=np.int64), np.zeros(nx * ny, dtype=np.int64)  # per point: intervals
    starts, ends = List.empty_list(np.int64), List.empty_list(np.int64)
    # a node: parent, code, departure, arrival, cell (-1: in the goal), heading, interval, steps used
    nodes = List()
    si, sj = int(round((x0 - ox) / h)), int(round((y0 - oy) / h))
    cell0 = si * ny + sj
    f0, c0 = _intervals_of(cell0, x0, y0, first, count, starts, ends, s_end, movers, reach2)
    iv0 = _interval_at(starts, ends, f0, c0, s0)
    empty = np.zeros(0, dtype=np.int64)
    if iv0 < 0 or not np.isfinite(heuristic[si, sj]):
        return empty, empty, empty, empty, 0
    nodes.append((-1, 0, s0, s0, cell0, START_HEADING, iv0, 0))
    heap = [(weight * heuristic[si, sj] / step_cm, 0, 0)]
    closed = Dict.empty(key_type=np.int64, value_type=np.int64)
    pushed, expanded, found = 1, 0, -1
    while heap:
        _, _, nid = heapq.heappop(heap)
        _, _, _, t, cell, k, iv, _ = nodes[nid]
        found = nid if cell < 0 else -1
        key = (cell * 17 + k) * MAX_INTERVALS + iv
        if found >= 0 or expanded >= max_states:  # in the goal, or the budget ran out (no proof of no plan)
            expanded = expanded if found >= 0 else -expanded
            break
        if key in closed:
            continue
        closed[key], expanded = nid, expanded + 1
        i, j = cell // ny, cell % ny
        x, y = ox + i * h, oy + j * h
        iv_end = ends[first[cell] + iv]
        least = _least_steps(heuristic[i, j], h, goal[2], step_cm)
        in_time = min(iv_end, s_end - least)  # the last arrival here that keeps to the interval and the time
        if k == START_HEADING:  # the start's turns to each lattice heading
            for k2 in range(16):
                node = (nid, -1 - k2, t, t + start_turns[k2], cell, k2, iv, start_turns[k2])
                pushed = _push(heap, nodes, node, node[3] + weight * heuristic[i, j] / step_cm, pushed, 0.0, in_time)
            continue
        for p in range(kind.shape[1]):
            d = table_steps[k, p]
            if kind[k, p] == 1:  # a turn in place
                f = t + d + weight * heuristic[i, j] / step_cm
                pushed = _push(heap, nodes, (nid, p, t, t + d, cell, heading[k, p], iv, d), f, pushed, 0.0, in_time)
                continue
            i2, j2 = i + table_di[k, p], j + table_dj[k, p]
            if not (0 <= i2 < nx and 0 <= j2 < ny) or not np.isfinite(heuristic[i2, j2]):
                continue
            dx, dy = table_di[k, p] * h / d, table_dj[k, p] * h / d
            ok, inside = _static_path_ok(x, y, dx, dy, d, threshold, raster, q, geometry, goal)
            if ok and inside > 0:  # the move enters the goal: it ends there
                td = _departure(x, y, dx, dy, inside, t, min(iv_end, s_end - inside), movers, reach2)
                if td >= 0:
                    node = (nid, p, td, td + inside, -1, k, 0, inside)
                    pushed = _push(heap, nodes, node, float(td + inside), pushed, 0.0, s_end)
            if not ok or inside > 0:
                continue
            cell2 = i2 * ny + j2
            f2, c2 = _intervals_of(cell2, ox + i2 * h, oy + j2 * h, first, count, starts, ends, s_end, movers, reach2)
            for q2 in range(c2):
                a2, b2 = starts[f2 + q2], ends[f2 + q2]
                if a2 > iv_end + d:
                    break
                td = _departure(x, y, dx, dy, d - 1, max(t, a2 - d), min(iv_end, b2 - d), movers, reach2)
                if td >= 0:
                    f = td + d + weight * heuristic[i2, j2] / step_cm
                    least2 = _least_steps(heuristic[i2, j2], h, goal[2], step_cm)
                    pushed = _push(heap, nodes, (nid, p, td, td + d, cell2, k, q2, d), f, pushed, least2, s_end)
    if found < 0:
        return empty, empty, empty, empty, expanded
    return (*_chain(nodes, found), expanded)


@njit(cache=True, error_model="numpy")
def _interval_at(starts, ends, first, count, step):
    """The index of the safe interval (of the ``count`` from ``first``) that holds ``step``; -1: none."""
    for k in range(count):
        if starts[first + k] <= step <= ends[first + k]:
            return k
    return -1


@njit(cache=True, error_model="numpy")
def _push(heap, nodes, node, f, pushed, least_steps, last_step):
    """Add ``node`` to the search with priority ``f``, unless the least steps it still needs take it past the
    last step; the count of nodes offered so far (the heap's tie-break)."""
    if node[3] + least_steps <= last_step:
        nodes.append(node)
        heapq.heappush(heap, (f, pushed, len(nodes) - 1))
    return pushed + 1


@njit(cache=True, error_model="numpy")
def _least_steps(way_cm, h, goal_r, step_cm):
    """A lower bound on the steps from a point whose 8-connected way to the goal is ``way_cm`` long: the way
    less two cells and the goal's radius (the lattice's slack), shortened to a straight line, at top speed."""
    return max(0.0, way_cm - 2.0 * h - goal_r) / (OCTILE * step_cm)


@njit(cache=True, error_model="numpy")
def _departure(x, y, dx, dy, steps, earliest, latest, movers, reach2):
    """The first departure step in [earliest, latest] at which the move's points clear the movers; -1: none."""
    for td in range(earliest, latest + 1):
        if _motion_ok(x, y, dx, dy, steps, td, movers, reach2):
            return td
    return -1


@njit(cache=True, error_model="numpy")
def _chain(nodes, found):
    """The moves from the start to node ``found``: heading before, code, departure, steps used (each (n,))."""
    chain = List.empty_list(np.int64)
    nid = found
    while nid > 0:
        chain.append(nid)
        nid = nodes[nid][0]
    n = len(chain)
    head_before, codes = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    departures, used = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    for m in range(n):
        node = nodes[chain[n - 1 - m]]
        head_before[m] = nodes[node[0]][5]
        codes[m], departures[m], used[m] = node[1], node[2], node[7]
    return head_before, codes, departures, used
