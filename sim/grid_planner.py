"""A short collision-free path on large arenas: Lazy Theta* on a grid of the robot's free positions.

The visibility graph of ``sim.planner`` is exact but tests pairs of free-space vertices, so its memory
grows with their square: a SLAM-like floor of 1559 boxes has about 6000 and needs more than 17 GB.  This
planner costs what the grid costs.  A cell is free when its centre keeps the robot's radius plus half a
cell's diagonal from every obstacle (``sim.bvh.clearance_in``, exact), so a robot anywhere in a free cell
touches nothing, and a segment through free cells only is collision-free.  Lazy Theta* (Nash, Koenig and
Tovey 2010) searches the 8-connected grid with any-angle parents, checking a parent's line of sight once,
when a cell is expanded.  Hand-written (numba) because no installed library searches any-angle paths on
a grid; the queue is ``sim.heap``, the fusion navigator's map's.

The path is a little longer than the shortest one: the margin of half a diagonal keeps it off corners,
and any-angle paths on a grid run up to a few per cent long.  ``tests/test_planner.py`` holds it to the
visibility graph on arenas both can plan.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .bvh import clearance_within
from .heap import pop_first, sift_up

MAX_CELLS = 2_000_000  # cells of the grid at most; a larger arena gets larger cells
MIN_CELL_CM = 1.0


def grid_cell_cm(width_cm: float, height_cm: float) -> float:
    """The planning grid's cell for an arena: 1 cm, or larger so that it has at most MAX_CELLS cells."""
    return max(MIN_CELL_CM, math.sqrt(width_cm * height_cm / MAX_CELLS))


@njit(cache=True, error_model="numpy")
def clearance_grid(world, xs, ys):
    """(len(xs), len(ys)): the clearance (cm, negative inside) of each point (xs[i], ys[j]) from row 0 of
    ``world`` (``sim.raycast.ArenaArrays``), its boxes searched through their hierarchy: what
    ``sim.geometry.static_clearances`` gives, without an array per obstacle."""
    clear = np.empty((xs.shape[0], ys.shape[0]))
    for i in range(xs.shape[0]):
        bound = math.inf
        for j in range(ys.shape[0]):
            clear[i, j] = clearance_within(world, 0, xs[i], ys[j], bound)
            if j + 1 < ys.shape[0]:  # clearance is 1-Lipschitz; the last term covers rounding
                bound = clear[i, j] + abs(ys[j + 1] - ys[j]) + 1e-9 * (1.0 + abs(clear[i, j]))
    return clear


@njit(cache=True, error_model="numpy")
def clearance_at(world, xs, ys):
    """(n,): the clearance (cm, negative inside) of each point (xs[k], ys[k]) from row 0 of ``world``."""
    clear = np.empty(xs.shape[0])
    for k in range(xs.shape[0]):
        clear[k] = clearance_within(world, 0, xs[k], ys[k], math.inf)
    return clear


def free_cells(world, radius_cm: float, cell_cm: float, rows: int, columns: int) -> np.ndarray:
    """(rows, columns) bool: whether each cell's centre keeps ``radius_cm`` plus half the cell's diagonal
    clear of row 0 of ``world``."""
    centres_x, centres_y = (np.arange(columns) + 0.5) * cell_cm, (np.arange(rows) + 0.5) * cell_cm
    return (clearance_grid(world, centres_x, centres_y) >= radius_cm + cell_cm * math.sqrt(0.5)).T


@njit(cache=True, error_model="numpy")
def line_of_sight(free, a, b):
    """Whether the segment between the centres of cells a and b (flat indices) crosses free cells only, every
    cell it touches tested (a corner crossing tests both cells beside it)."""
    columns = free.shape[1]
    i0, j0, i1, j1 = a // columns, a % columns, b // columns, b % columns
    di, dj = abs(i1 - i0), abs(j1 - j0)
    si, sj = (1 if i1 > i0 else -1), (1 if j1 > j0 else -1)
    i, j = i0, j0
    error = dj - di  # walks the cells the segment crosses (the supercover line on centre-to-centre segments)
    while i != i1 or j != j1:
        if not free[i, j]:
            return False
        if error > 0:
            j += sj
            error -= 2 * di
        elif error < 0:
            i += si
            error += 2 * dj
        else:  # through a corner: both cells beside it
            if not (free[i + si, j] and free[i, j + sj]):
                return False
            i += si
            j += sj
            error += 2 * (dj - di)
    return free[i1, j1]


@njit(cache=True, inline="always", error_model="numpy")
def _cells_apart(a, b, columns):
    return math.sqrt(((a // columns) - (b // columns)) ** 2 + ((a % columns) - (b % columns)) ** 2)


@njit(cache=True, error_model="numpy")
def _best_settled_neighbour(free, settled, distance, c):
    """The settled 8-neighbour of cell c through which c is nearest the start: (cell, distance)."""
    rows, columns = free.shape
    ci, cj = c // columns, c % columns
    best, best_d = -1, math.inf
    for di in range(-1, 2):
        for dj in range(-1, 2):
            ii, jj = ci + di, cj + dj
            if (di == 0 and dj == 0) or ii < 0 or jj < 0 or ii >= rows or jj >= columns:
                continue
            n = ii * columns + jj
            if settled[n] and distance[n] + math.sqrt(di * di + dj * dj) < best_d:
                best, best_d = n, distance[n] + math.sqrt(di * di + dj * dj)
    return best, best_d


@njit(cache=True, error_model="numpy")
def lazy_theta_star(free, start, goal):
    """Any-angle path over free cells from ``start`` to ``goal`` (flat cell indices, both free).

    Returns the path's cells (K,) int64, start first, empty when none; consecutive cells see each other.
    """
    rows, columns = free.shape
    n = rows * columns
    distance = np.full(n, math.inf)
    estimate = np.empty(n)
    parent = np.full(n, -1, dtype=np.int64)
    settled = np.zeros(n, dtype=np.bool_)
    heap = np.empty(n, dtype=np.int32)
    slot = np.full(n, -1, dtype=np.int32)
    gi, gj = goal // columns, goal % columns
    distance[start], estimate[start], parent[start] = 0.0, _cells_apart(start, goal, columns), start
    heap[0], slot[start], queued = start, 0, 1
    while queued > 0:
        c = pop_first(heap, slot, estimate, distance, queued)
        queued -= 1
        if c != start and not line_of_sight(free, parent[c], c):  # lazy: the parent was assumed in sight
            parent[c], distance[c] = _best_settled_neighbour(free, settled, distance, c)
        settled[c] = True
        if c == goal:
            break
        p, ci, cj = parent[c], c // columns, c % columns
        for di in range(-1, 2):
            for dj in range(-1, 2):
                ii, jj = ci + di, cj + dj
                if (di == 0 and dj == 0) or ii < 0 or jj < 0 or ii >= rows or jj >= columns or not free[ii, jj]:
                    continue
                if di != 0 and dj != 0 and not (free[ci + di, cj] and free[ci, cj + dj]):
                    continue  # no corner cutting
                m = ii * columns + jj
                through = distance[p] + _cells_apart(p, m, columns)
                if settled[m] or through >= distance[m]:
                    continue
                distance[m], parent[m] = through, p
                estimate[m] = through + math.sqrt((ii - gi) ** 2 + (jj - gj) ** 2)
                if slot[m] < 0:
                    heap[queued], slot[m] = m, queued
                    queued += 1
                sift_up(heap, slot, estimate, distance, slot[m])
    if not settled[goal]:
        return np.zeros(0, dtype=np.int64)
    count, c = 1, goal
    while c != start:
        c = parent[c]
        count += 1
    path = np.empty(count, dtype=np.int64)
    c = goal
    for k in range(count - 1, -1, -1):
        path[k] = c
        c = parent[c]
    return path
