"""The ``narrow`` level's constrained corridors: a 4.5 m x 2 m corridor filled with boxes on a grid by a
cellular automaton, whose widest way from start to goal is 1.1-2 times the robot's diameter.

A draw: cells of :data:`NARROW` ``cell`` cm; each cell blocked with probability ``fill``; then one step of
the cave rule (a cell is blocked when 5 of its 8 neighbours are, or when it is and 4 are; outside the
corridor counts as blocked); the first and last 35 cm kept clear for the start and the goal.  The blocked
cells become merged boxes (``sim.maps.grid_boxes``).  A draw is kept when its *widest passage* (twice the
largest clearance a way from start to goal can keep, :func:`widest_passage_cm`) lies in ``passage`` times
the robot's diameter and the planner finds a way; otherwise the same generator draws again.  So every
corridor is solvable and none has a way wider than twice the robot; pockets of the automaton's caves are
its dead ends.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from .arena import Arena, ArenaError
from .maps import FREE, OCCUPIED, OccupancyGrid, grid_boxes
from .planner import solvable
from .robot import KHEPERA3

#: The generator's ranges: cell side (cm), share of cells blocked before the automaton's step, and the
#: widest passage allowed, in robot diameters.
NARROW = {"cell": (11.0, 15.0), "fill": (0.4, 0.5), "passage": (1.1, 2.0)}
CLEAR_END_CM = 35.0  # kept free at each end of the corridor, for the start and the goal
START_X_CM = 17.5  # the start's and the goal's distance from the corridor's ends: clear by the planner's margin


def cellular_automaton(rng: np.random.Generator, rows: int, columns: int, fill: float) -> np.ndarray:
    """(rows, columns) bool, True where blocked: cells blocked with probability ``fill``, then one step of
    the cave rule (module docstring), the outside counting as blocked."""
    blocked = rng.random((rows, columns)) < fill
    padded = np.pad(blocked, 1, constant_values=True)
    window = np.ones((3, 3), dtype=int)
    window[1, 1] = 0
    neighbours = ndimage.convolve(padded.astype(int), window, mode="constant")[1:-1, 1:-1]
    return (neighbours >= 5) | (blocked & (neighbours >= 4))


def widest_passage_cm(blocked: np.ndarray, cell_cm: float, start, goal, pixel_cm: float = 1.0) -> float:
    """Twice the largest clearance a way from ``start`` to ``goal`` (x, y cm) can keep from the blocked
    cells and the corridor's walls: the widest gap the robot must pass (the start's and the goal's own
    clearances bound it too).  Clearance is measured on pixels of about ``pixel_cm`` (exact to half a
    pixel); 0 when start and goal are not joined at all.

    Parameters
    ----------
    blocked : (rows, columns) bool, row 0 the lowest y.   cell_cm : a cell's side.
    """
    k = max(1, round(cell_cm / pixel_cm))
    pixel = cell_cm / k
    fine = np.pad(np.kron(blocked, np.ones((k, k), dtype=bool)), 1, constant_values=True)
    clearance = ndimage.distance_transform_edt(~fine) * pixel - pixel / 2
    s = (int(start[1] / pixel) + 1, int(start[0] / pixel) + 1)
    g = (int(goal[1] / pixel) + 1, int(goal[0] / pixel) + 1)
    levels = np.unique(clearance[clearance > 0])
    lo, hi = -1, int(np.searchsorted(levels, min(clearance[s], clearance[g]), side="right")) - 1
    while lo < hi:  # the largest level at which start and goal are still in one free region
        mid = (lo + hi + 1) // 2
        regions, _ = ndimage.label(clearance >= levels[mid])
        lo, hi = (mid, hi) if regions[s] and regions[s] == regions[g] else (lo, mid - 1)
    return 2.0 * float(levels[lo]) if lo >= 0 else 0.0


def arena_passage_cm(arena: Arena, pixel_cm: float = 0.5) -> float:
    """:func:`widest_passage_cm` measured on an arena's own boxes (axis-aligned), rasterized at ``pixel_cm``,
    not on the cells they came from."""
    rows, columns = round(arena.height / pixel_cm), round(arena.width / pixel_cm)
    y, x = (np.mgrid[0:rows, 0:columns] + 0.5) * pixel_cm
    blocked = np.zeros((rows, columns), dtype=bool)
    for b in arena.boxes:
        blocked |= (np.abs(x - b.x) < b.w / 2) & (np.abs(y - b.y) < b.h / 2)
    return widest_passage_cm(blocked, pixel_cm, arena.start[:2], arena.goal[:2], pixel_cm=pixel_cm)


def generate_narrow(
    seed: int, *, length_cm: float = 450.0, width_cm: float = 200.0, max_time_s: float = 120.0, max_tries: int = 500
) -> Arena:
    """A constrained corridor (module docstring), the robot driving its length along x: the start within
    the first 35 cm, the goal within the last.  Arena ``narrow_{seed}``; always solvable."""
    rng = np.random.default_rng(seed)
    diameter = 2 * KHEPERA3.radius_cm
    low, high = (share * diameter for share in NARROW["passage"])
    for _ in range(max_tries):
        cell = rng.uniform(*NARROW["cell"])
        rows, columns = int(width_cm // cell), int(length_cm // cell)
        blocked = cellular_automaton(rng, rows, columns, rng.uniform(*NARROW["fill"]))
        clear = math.ceil(CLEAR_END_CM / cell)
        blocked[:, :clear] = blocked[:, -clear:] = False
        width, height = columns * cell, rows * cell
        start = (START_X_CM, rng.uniform(30.0, height - 30.0))
        goal = (width - START_X_CM, rng.uniform(30.0, height - 30.0))
        heading = rng.uniform(-math.pi, math.pi)
        if not low <= widest_passage_cm(blocked, cell, start, goal) <= high:
            continue
        grid = OccupancyGrid(np.where(blocked, OCCUPIED, FREE).astype(np.int8), cell / 100.0)
        arena = Arena(
            name=f"narrow_{seed}",
            width=width,
            height=height,
            start=(*start, heading),
            goal=(*goal, 5.0),
            boxes=tuple(grid_boxes(grid)),
            max_time_s=max_time_s,
            source=f"generate_narrow(seed={seed})",
        )
        if solvable(arena, KHEPERA3.radius_cm + 10.0):
            return arena
    raise ArenaError(f"generate_narrow(seed={seed}): no corridor in {max_tries} tries")
