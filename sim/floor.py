"""A SLAM-like building floor as an occupancy grid: rooms off a corridor, ragged walls, clutter, unknown space.

What a robot's SLAM writes of an office floor, drawn from a seeded generator so the lab can ship one and
test on more:

- the building: a rectangle of outer walls, unknown outside; a corridor along its length, rooms either side
  of it, each with a door onto it, some of them split again with a door between the halves;
- walls 2-3 cells thick whose faces are ragged (cells added and removed at random along them, as scan
  matching leaves them), and a few cells of clutter noise in free space;
- furniture (desks, cabinets, chairs) in the rooms, kept off the doors, and the unknown shadows a scan leaves
  behind some of it; a few rooms never entered, unknown behind a closed door.

:func:`floor_scenarios` picks start / goal pairs across it for arena files in the map's frame.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from .maps import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

DOOR_M = 0.9  # a door's width
CORRIDOR_M = 1.8  # the corridor's width
ROOM_M = (3.0, 5.0)  # a room's width along the corridor


def generate_floor(rng: np.random.Generator, width_m: float = 24.0, height_m: float = 16.0, cell_cm: float = 5.0):
    """A floor of ``width_m`` x ``height_m`` in cells of ``cell_cm`` (:class:`sim.maps.OccupancyGrid`, origin at
    the map frame's (0, 0)).  Same generator state, same floor."""
    cell = cell_cm / 100.0
    rows, columns = round(height_m / cell), round(width_m / cell)
    walls = np.zeros((rows, columns), dtype=bool)
    inside = np.zeros_like(walls)
    margin = round(0.4 / cell)
    inside[margin:-margin, margin:-margin] = True
    thick = 3
    _rectangle(walls, margin, margin, rows - margin, columns - margin, thick)
    middle = rows // 2 + int(rng.integers(-rows // 10, rows // 10 + 1))
    half = round(CORRIDOR_M / cell / 2)
    corridor = (middle - half, middle + half)
    doors = []
    unexplored = []
    for side, (low, high) in enumerate(((margin, corridor[0]), (corridor[1], rows - margin))):
        row_wall = corridor[0] if side == 0 else corridor[1]
        walls[row_wall - 1 : row_wall + 1, margin : columns - margin] = True
        x = margin
        while x < columns - margin - round(ROOM_M[0] / cell):
            room = round(rng.uniform(*ROOM_M) / cell)
            end = min(x + room, columns - margin)
            if columns - margin - end < round(ROOM_M[0] / cell):
                end = columns - margin
            walls[low:high, end - 1 : end + 1] = end < columns - margin
            door = int(rng.integers(x + 4, max(x + 5, end - round(DOOR_M / cell) - 4)))
            doors.append((row_wall, door))
            if rng.random() < 0.4 and high - low > round(5.0 / cell):  # split into two, a door between
                split = (low + high) // 2
                walls[split - 1 : split + 1, x:end] = True
                inner = int(rng.integers(x + 4, max(x + 5, end - round(DOOR_M / cell) - 4)))
                doors.append((split, inner))
            elif rng.random() < 0.15:
                unexplored.append((low, high, x, end))
            x = end
    furniture = _furniture(rng, inside & ~walls, walls, cell)
    door_cells = round(DOOR_M / cell)
    keep_clear = np.zeros_like(walls)
    for r, c in doors:
        walls[r - thick : r + thick, c : c + door_cells] = False
        keep_clear[max(r - 14, 0) : r + 14, max(c - 4, 0) : c + door_cells + 4] = True
    furniture &= ~keep_clear
    occupied = _ragged(rng, walls) | furniture
    occupied |= (rng.random(walls.shape) < 0.0006) & inside & ~keep_clear  # scan noise
    cells = np.full(walls.shape, UNKNOWN, dtype=np.int8)
    cells[inside] = FREE
    cells[occupied] = OCCUPIED
    cells[_shadows(rng, furniture) & (cells == FREE)] = UNKNOWN
    for low, high, x, end in unexplored:
        cells[low + 2 : high - 2, x + 2 : end - 2] = UNKNOWN
    return OccupancyGrid(cells, cell, (0.0, 0.0, 0.0), "sim.floor.generate_floor")


def _rectangle(walls, r0, c0, r1, c1, thick):
    walls[r0 : r0 + thick, c0:c1] = walls[r1 - thick : r1, c0:c1] = True
    walls[r0:r1, c0 : c0 + thick] = walls[r0:r1, c1 - thick : c1] = True


def _furniture(rng, free, walls, cell):
    """Desks and cabinets against the walls and chairs in the open: True where they stand."""
    items = np.zeros_like(free)
    rows, columns = free.shape
    for _ in range(int(free.sum() * cell * cell / 4.0)):  # about one piece per 4 square metres
        r, c = int(rng.integers(0, rows)), int(rng.integers(0, columns))
        if not free[r, c]:
            continue
        chair = rng.random() < 0.5
        size = rng.uniform(0.3, 0.5, 2) if chair else rng.uniform([0.5, 0.6], [0.8, 1.6])
        h, w = (max(2, round(s / cell)) for s in (size if rng.random() < 0.5 else size[::-1]))
        patch = (slice(r, min(r + h, rows)), slice(c, min(c + w, columns)))
        if free[patch].all() and not walls[max(r - 12, 0) : r + h + 12, max(c - 12, 0) : c + w + 12].all():
            items[patch] = True
    return items


def _ragged(rng, walls):
    """The walls with cells added and removed along their faces."""
    face = ndimage.binary_dilation(walls) & ~walls
    grown = walls | (face & (rng.random(walls.shape) < 0.25))
    inner = walls & ~ndimage.binary_erosion(walls)
    thick_enough = ndimage.binary_erosion(walls, iterations=1)
    eaten = inner & (rng.random(walls.shape) < 0.1) & ndimage.binary_dilation(thick_enough)
    return grown & ~eaten


def _shadows(rng, furniture):
    """Unknown cells a scan leaves behind some pieces of furniture: a band along one side of each of them."""
    labels, _ = ndimage.label(furniture)
    shadow = np.zeros_like(furniture)
    for piece in ndimage.find_objects(labels):
        if rng.random() < 0.5:
            continue
        r, c = piece
        depth = int(rng.integers(2, 6))
        side = int(rng.integers(0, 4))
        if side == 0:
            shadow[r.stop : r.stop + depth, c] = True
        elif side == 1:
            shadow[max(r.start - depth, 0) : r.start, c] = True
        elif side == 2:
            shadow[r, c.stop : c.stop + depth] = True
        else:
            shadow[r, max(c.start - depth, 0) : c.start] = True
    return shadow


def floor_scenarios(grid: OccupancyGrid, rng: np.random.Generator, count: int, *, min_apart_m: float, clear_m: float):
    """``count`` start / goal pairs (m, the map's frame) in free space ``clear_m`` from anything not free, at
    least ``min_apart_m`` apart: a list of (x, y, heading_deg, goal_x, goal_y)."""
    blocked = grid.cells != FREE
    clearance = ndimage.distance_transform_edt(~blocked) * grid.resolution_m
    rows, columns = np.nonzero(clearance >= clear_m)
    centres = np.column_stack([(columns + 0.5), (rows + 0.5)]) * grid.resolution_m
    pairs = []
    while len(pairs) < count:
        start, goal = centres[rng.integers(0, len(centres), 2)]
        if math.dist(start, goal) >= min_apart_m:
            heading = float(rng.uniform(-180.0, 180.0))
            pairs.append((float(start[0]), float(start[1]), round(heading, 1), float(goal[0]), float(goal[1])))
    return pairs


FLOOR_SEED = 1  # the shipped floor_1: generate_floor(default_rng(1)), 20 pairs from default_rng(2)
SCENARIOS, MIN_APART_M, CLEAR_M, MAX_TIME_S = 20, 8.0, 0.3, 600.0


def write_floor(conf_dir) -> list:
    """Write the shipped floor into a ``conf`` folder: ``maps/floor_1.yaml`` and ``.pgm`` (a ROS map),
    ``maps/floor_1/pair_NN.yaml`` (its start / goal pairs as arena files in the map's frame, each reachable
    by the Khepera III) and ``env/floor_1.yaml`` (the first pair, as the env ``floor_1``).  Returns the
    paths written."""
    from pathlib import Path

    import yaml

    from .loading import load_env
    from .maps import write_ros_map

    conf = Path(conf_dir)
    grid = generate_floor(np.random.default_rng(FLOOR_SEED))
    written = [write_ros_map(grid, conf / "maps" / "floor_1.yaml")]
    written.append(written[0].with_suffix(".pgm"))
    folder = conf / "maps" / "floor_1"
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(FLOOR_SEED + 1)
    header = "# A start / goal pair on floor_1 (sim.floor), written by\n#   python -m sim.floor conf\n"
    kept = []
    while len(kept) < SCENARIOS:
        for sx, sy, heading, gx, gy in floor_scenarios(grid, rng, 1, min_apart_m=MIN_APART_M, clear_m=CLEAR_M):
            pair = {
                "name": f"floor_1_pair_{len(kept) + 1:02d}",
                "map": "../floor_1.yaml",
                "start": {"frame": "map", "x_m": round(sx, 3), "y_m": round(sy, 3), "heading_deg": heading},
                "goal": {"frame": "map", "x_m": round(gx, 3), "y_m": round(gy, 3), "radius_m": 0.05},
                "max_time_s": MAX_TIME_S,
            }
            path = folder / f"pair_{len(kept) + 1:02d}.yaml"
            path.write_text(header + yaml.safe_dump(pair, sort_keys=False))
            try:
                load_env(path)  # checks the goal is reachable
            except ValueError:
                continue
            kept.append(pair)
            written.append(path)
    env = dict(kept[0], name="floor_1", map="../maps/floor_1.yaml")
    env_header = "# floor_1's first start / goal pair (sim.floor; its 20 pairs are conf/maps/floor_1/), written by\n"
    env_path = conf / "env" / "floor_1.yaml"
    env_path.parent.mkdir(parents=True, exist_ok=True)
    env_path.write_text(env_header + "#   python -m sim.floor conf\n" + yaml.safe_dump(env, sort_keys=False))
    return written + [env_path]


if __name__ == "__main__":
    import sys

    for path in write_floor(sys.argv[1] if len(sys.argv) > 1 else "conf"):
        print(path)
