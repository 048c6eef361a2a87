"""The small arenas the policy tests drive: an open 3 m x 2 m room from (60, 100) to (240, 100), and what
they put across the way."""

import numpy as np

from sim import parse_arena


def wall(a, b):
    return {"type": "wall", "from": list(a), "to": list(b), "thickness": 3}


def open_arena(obstacles=(), heading_deg=0.0, max_time_s=60.0):
    """The open room with ``obstacles``, the robot at (60, 100) heading ``heading_deg``, the goal at (240, 100)."""
    return parse_arena(
        {
            "name": "open",
            "arena": {"width": 300, "height": 200},
            "start": {"x": 60, "y": 100, "heading_deg": heading_deg},
            "goal": {"x": 240, "y": 100, "radius": 5},
            "obstacles": list(obstacles),
            "max_time_s": max_time_s,
        }
    )


DISC = [{"type": "circle", "x": 150, "y": 100, "r": 15}]  # across the straight line to the goal
# a U of thin walls across the way, its opening toward the start
CUP = [wall((170, 60), (170, 140)), wall((130, 60), (171.5, 60)), wall((130, 140), (171.5, 140))]
PEN = [  # a closed square around the goal
    wall((215, 75), (265, 75)),
    wall((265, 75), (265, 125)),
    wall((265, 125), (215, 125)),
    wall((215, 125), (215, 75)),
]


def random_map_arena(seed: int, cells: int = 120, cell_cm: float = 2.0):
    """A random occupancy grid (blobs of blocked cells) as the merged boxes an arena file's ``map`` becomes,
    plus a few turned boxes: hundreds of boxes."""
    from scipy.ndimage import binary_opening

    from sim.maps import FREE, OCCUPIED, OccupancyGrid, grid_boxes

    rng = np.random.default_rng(seed)
    blocked = binary_opening(rng.random((cells, cells)) < 0.45, iterations=1)
    grid = OccupancyGrid(np.where(blocked, OCCUPIED, FREE).astype(np.int8), cell_cm / 100.0)
    turned = [
        {"type": "box", "x": float(x), "y": float(y), "w": 12.0, "h": 3.0, "angle_deg": float(a)}
        for x, y, a in zip(*rng.uniform([20, 20, 0], [220, 220, 180], (3, 3)).T)
    ]
    obstacles = [{"type": "box", "x": b.x, "y": b.y, "w": b.w, "h": b.h} for b in grid_boxes(grid)] + turned
    size = cells * cell_cm
    return parse_arena(
        {
            "name": f"map{seed}",
            "arena": {"width": size, "height": size},
            "start": {"x": 1, "y": 1},
            "goal": {"x": size - 1, "y": size - 1},
            "obstacles": obstacles,
        }
    )
