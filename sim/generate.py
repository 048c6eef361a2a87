"""Random arenas for benchmark suites, at named difficulty levels, always solvable.

``generate_env(seed, level="sparse")`` draws an arena from its own
``numpy.random.Generator(seed)``: the same seed gives the same arena.  Start
and goal lie in opposite corners' regions; obstacles keep clear of both;
an arena the planner cannot solve is redrawn (from the same generator).
"""

from __future__ import annotations

import math

import numpy as np

from .arena import Arena, ArenaError, Box, Circle, MovingCircle
from .geometry import point_clearance
from .planner import optimal_path
from .robot import KHEPERA3

LEVELS = {
    # n_static range, circle radius range (cm), box side range (cm), moving count
    "sparse": {"n_static": (3, 5), "radius": (6.0, 15.0), "side": (10.0, 30.0)},
    "dense": {"n_static": (8, 12), "radius": (6.0, 15.0), "side": (10.0, 30.0)},
}


def generate_env(
    seed: int,
    *,
    level: str = "sparse",
    n_static: int | None = None,
    n_moving: int = 0,
    width: float = 250.0,
    height: float = 250.0,
    max_time_s: float = 60.0,
    max_tries: int = 200,
) -> Arena:
    """A random solvable arena.

    Parameters
    ----------
    seed : int
    level : {'sparse', 'dense'}
        Sets the number of static obstacles (3-5 or 8-12) unless ``n_static`` is given.
    n_moving : int
        Moving circles crossing the arena on straight ping-pong tracks.
    """
    if level not in LEVELS:
        raise ValueError(f"level must be one of {sorted(LEVELS)}, got {level!r}")
    spec = LEVELS[level]
    rng = np.random.default_rng(seed)
    margin = KHEPERA3.radius_cm + 10.0
    for _ in range(max_tries):
        corner = rng.integers(4)
        sx, sy = rng.uniform(20, 0.25 * width), rng.uniform(20, 0.25 * height)
        gx, gy = rng.uniform(0.75 * width, width - 20), rng.uniform(0.75 * height, height - 20)
        if corner & 1:
            sx, gx = width - sx, width - gx
        if corner & 2:
            sy, gy = height - sy, height - gy
        heading = rng.uniform(-math.pi, math.pi)
        count = n_static if n_static is not None else int(rng.integers(spec["n_static"][0], spec["n_static"][1] + 1))
        circles, boxes = [], []
        for _k in range(count):
            x, y = rng.uniform(25, width - 25), rng.uniform(25, height - 25)
            if rng.random() < 0.6:
                circles.append(Circle(x, y, rng.uniform(*spec["radius"])))
            else:
                boxes.append(Box(x, y, rng.uniform(*spec["side"]), rng.uniform(*spec["side"]), rng.uniform(0, math.pi)))
        moving = []
        for _k in range(n_moving):
            along_x = rng.random() < 0.5
            c = rng.uniform(0.3, 0.7) * (height if along_x else width)
            a, b = (20.0, c), (width - 20.0, c)
            if not along_x:
                a, b = (c, 20.0), (c, height - 20.0)
            moving.append(MovingCircle(rng.uniform(5, 10), (a, b), rng.uniform(3, 8), "pingpong"))
        arena = Arena(
            name=f"{level}_{seed}",
            width=width,
            height=height,
            start=(sx, sy, heading),
            goal=(gx, gy, 5.0),
            circles=tuple(circles),
            boxes=tuple(boxes),
            moving=tuple(moving),
            max_time_s=max_time_s,
            source=f"generate_env(seed={seed}, level={level!r})",
        )
        if point_clearance(arena, sx, sy)[0] < margin or point_clearance(arena, gx, gy)[0] < margin:
            continue
        try:
            optimal_path(arena)
        except ArenaError:
            continue
        return arena
    raise ArenaError(f"generate_env(seed={seed}, level={level!r}): no solvable arena in {max_tries} tries")


def generate_suite(level: str, n: int, *, seed: int = 0, **kwargs) -> list[Arena]:
    """``n`` arenas of one level from seeds ``seed * 100_003 + i`` (disjoint suites for disjoint seeds)."""
    return [generate_env(seed * 100_003 + i, level=level, **kwargs) for i in range(n)]
