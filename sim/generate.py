"""Random arenas for benchmark suites, at named difficulty levels, always solvable.

``generate_env(seed, level="sparse")`` draws an arena from its own
``numpy.random.Generator(seed)``: the same seed gives the same arena.  Start
and goal lie in opposite corners' regions; obstacles keep clear of both;
an arena the planner cannot solve (for the robot's radius) is redrawn, from
the same generator.

Levels (their definitions, with their seeds, are ``sim.levels.LEVELS``):

``sparse``, ``dense``
    3-5 or 8-12 circles (60 %) and boxes.
``cluttered``
    8-12 obstacles mixed: circles, boxes, thin walls and L-shapes.
``trap``
    A U-shaped cup of thin walls across the straight line from start to goal,
    opening toward the start, plus 2-4 circles and boxes: a robot that heads
    for the goal drives into the cup and must leave it the way it came.
``moving``
    ``dense`` plus 2-4 moving circles crossing the arena.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .arena import Arena, ArenaError, Box, Circle, MovingCircle, arena_yaml, wall_box
from .geometry import point_clearance, static_clearances
from .levels import level as level_named
from .narrow import generate_narrow
from .planner import solvable
from .robot import KHEPERA3

WALL_THICKNESS_CM = 3.0


def _shape(rng, spec, kind, x, y, circles, boxes):
    """Draw one obstacle of ``kind`` near (x, y) into ``circles`` or ``boxes``."""
    t = WALL_THICKNESS_CM
    if kind == "circle":
        circles.append(Circle(x, y, rng.uniform(*spec.radius)))
    elif kind == "box":
        boxes.append(Box(x, y, rng.uniform(*spec.side), rng.uniform(*spec.side), rng.uniform(0, math.pi)))
    elif kind == "wall":
        boxes.append(Box(x, y, rng.uniform(25.0, 70.0), t, rng.uniform(0, math.pi)))
    else:  # an L: two walls from one corner, at right angles
        angle, a, b = rng.uniform(0, 2 * math.pi), rng.uniform(20.0, 45.0), rng.uniform(20.0, 45.0)
        ux, uy = math.cos(angle), math.sin(angle)
        boxes.append(wall_box((x - t / 2 * ux, y - t / 2 * uy), (x + a * ux, y + a * uy), t))
        boxes.append(wall_box((x + t / 2 * uy, y - t / 2 * ux), (x - b * uy, y + b * ux), t))


def _cup(rng, start, goal):
    """Three thin walls (boxes) of a U across the line from start to goal, its opening toward the start."""
    (sx, sy), (gx, gy) = start, goal
    length = math.hypot(gx - sx, gy - sy)
    ux, uy = (gx - sx) / length, (gy - sy) / length  # toward the goal
    nx, ny = -uy, ux
    along, width, depth = rng.uniform(0.45, 0.6) * length, rng.uniform(50.0, 80.0), rng.uniform(30.0, 45.0)
    cx, cy = sx + along * ux, sy + along * uy  # the cup's middle
    bx, by = cx + depth / 2 * ux, cy + depth / 2 * uy  # the middle of its bottom, the side toward the goal
    t = WALL_THICKNESS_CM
    corners = [(bx + side * width / 2 * nx, by + side * width / 2 * ny) for side in (-1, 1)]
    walls = [wall_box(corners[0], corners[1], t)]
    for x, y in corners:  # the two sides, from the bottom back toward the start
        walls.append(wall_box((x + t / 2 * ux, y + t / 2 * uy), (x - depth * ux, y - depth * uy), t))
    return walls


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
    level : a name in ``sim.levels.LEVELS`` (the module docstring)
        Sets the obstacles; ``n_static`` overrides their number.
    n_moving : int
        Moving circles crossing the arena on straight ping-pong tracks (the ``moving`` level draws
        2-4, at least this many).
    """
    spec = level_named(level)
    if spec.generator != "scatter":
        return _other_generator(spec, seed)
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
        count = n_static if n_static is not None else int(rng.integers(spec.n_static[0], spec.n_static[1] + 1))
        circles, boxes = [], []
        shapes = spec.shapes
        for _k in range(count):
            x, y = rng.uniform(25, width - 25), rng.uniform(25, height - 25)
            if shapes is None:  # sparse and dense draw exactly as they always have
                kind = "circle" if rng.random() < 0.6 else "box"
            else:
                kind = str(rng.choice(list(shapes), p=list(shapes.values())))
            _shape(rng, spec, kind, x, y, circles, boxes)
        if spec.cup:
            boxes.extend(_cup(rng, (sx, sy), (gx, gy)))
        if spec.moving is not None:
            n_moving = max(n_moving, int(rng.integers(spec.moving[0], spec.moving[1] + 1)))
        arena = Arena(
            name=f"{level}_{seed}",
            width=width,
            height=height,
            start=(sx, sy, heading),
            goal=(gx, gy, 5.0),
            circles=tuple(circles),
            boxes=tuple(boxes),
            max_time_s=max_time_s,
            source=f"generate_env(seed={seed}, level={level!r})",
        )
        moving = _movers(rng, spec, n_moving, arena)
        if moving is None:
            continue
        arena = replace(arena, moving=moving)
        if solvable(arena, margin):
            return arena
    raise ArenaError(f"generate_env(seed={seed}, level={level!r}): no solvable arena in {max_tries} tries")


def _movers(rng, spec, n_moving: int, arena: Arena, tries: int = 50):
    """``n_moving`` movers on straight ping-pong tracks across ``arena``, the first ``spec.head_on`` share along
    the line from the goal to the start; for a level whose movers keep to free space, each track is drawn
    again until it clears the static obstacles (None: no such track in ``tries``)."""
    (sx, sy, _), (gx, gy, _) = arena.start, arena.goal
    width, height = arena.width, arena.height
    moving = []
    head_on = round(spec.head_on * n_moving)
    for k in range(n_moving):
        for _ in range(tries if spec.movers_in_free_space else 1):
            if k < head_on:
                track = _head_on_track(rng, (sx, sy), (gx, gy))
            else:
                along_x = rng.random() < 0.5
                c = rng.uniform(0.3, 0.7) * (height if along_x else width)
                track = ((20.0, c), (width - 20.0, c)) if along_x else ((c, 20.0), (c, height - 20.0))
            mover = MovingCircle(rng.uniform(5, 10), track, rng.uniform(*spec.mover_speed), "pingpong")
            if not spec.movers_in_free_space or _track_clear(arena, mover):
                break
        else:
            return None
        moving.append(mover)
    return tuple(moving)


def _track_clear(arena: Arena, mover: MovingCircle, step_cm: float = 1.0) -> bool:
    """Whether a mover's whole track keeps its radius plus 1 cm from every static obstacle."""
    (x0, y0), (x1, y1) = mover.waypoints[0], mover.waypoints[-1]
    f = np.linspace(0.0, 1.0, max(2, int(math.hypot(x1 - x0, y1 - y0) / step_cm) + 1))
    d = static_clearances(arena, x0 + f * (x1 - x0), y0 + f * (y1 - y0))
    nearest = min((d[k].min() for k in ("circles", "boxes") if d[k].size), default=math.inf)
    return nearest >= mover.r + 1.0


def _head_on_track(rng, start, goal):
    """A mover's track along the line from the goal to the start, a little to one side: from 85 % of the way
    (it sets off near the goal) back to 15 %, clear of the robot's start."""
    (sx, sy), (gx, gy) = start, goal
    length = math.hypot(gx - sx, gy - sy)
    nx, ny = (sy - gy) / length, (gx - sx) / length
    offset = rng.uniform(-15.0, 15.0)
    return tuple((sx + f * (gx - sx) + offset * nx, sy + f * (gy - sy) + offset * ny) for f in (0.85, 0.15))


def _other_generator(spec, seed: int) -> Arena:
    """An arena of a level with its own generator (``narrow``, ``office``), named after the level."""
    arena = generate_narrow(seed) if spec.generator == "narrow" else generate_office(seed)
    return replace(arena, name=f"{spec.name}_{seed}")


def generate_suite(level: str, n: int, *, seed: int = 0, **kwargs) -> list[Arena]:
    """``n`` arenas of one level from seeds ``seed * 100_003 + i`` (disjoint suites for disjoint seeds)."""
    return [generate_env(seed * 100_003 + i, level=level, **kwargs) for i in range(n)]


def jittered_starts(arena: Arena, count: int, jitter_cm: float, jitter_deg: float, rng: np.random.Generator):
    """``count`` starts (x, y, heading_rad) around the arena's, each clear of obstacles; the first is the arena's."""
    starts = [tuple(arena.start)]
    r = KHEPERA3.radius_cm
    while len(starts) < count:
        for _ in range(100):
            x = arena.start[0] + rng.uniform(-jitter_cm, jitter_cm)
            y = arena.start[1] + rng.uniform(-jitter_cm, jitter_cm)
            heading = arena.start[2] + math.radians(rng.uniform(-jitter_deg, jitter_deg))
            inside = r < x < arena.width - r and r < y < arena.height - r
            if inside and point_clearance(arena, x, y)[0] > r + 1.0:
                starts.append((x, y, heading))
                break
        else:
            starts.append(tuple(arena.start))
    return starts


#: The office generator's ranges: doorway width, furniture per room, desk sides and post radius (cm).
OFFICE = {"door": (45.0, 70.0), "furniture": (0, 3), "desk": (20.0, 60.0), "post": (6.0, 15.0), "extra_doors": 0.3}


def _room_doors(rng, rows: int, cols: int, extra: float) -> set[tuple[tuple[int, int], tuple[int, int]]]:
    """The pairs of neighbouring rooms (row, col) joined by a doorway: a random spanning tree, so that
    every room is reached, plus each other pair with probability ``extra``."""
    pairs = _all_pairs(rows, cols)
    seen, doors, frontier = {(0, 0)}, set(), [p for p in pairs if (0, 0) in p]
    while frontier:
        a, b = frontier.pop(int(rng.integers(len(frontier))))
        new = b if a in seen else a
        if new in seen:
            continue
        seen.add(new)
        doors.add((a, b))
        frontier += [p for p in pairs if new in p and not (p[0] in seen and p[1] in seen)]
    return doors | {p for p in pairs if p not in doors and rng.random() < extra}


def _wall_with_door(rng, a, b, door, t):
    """The wall from point ``a`` to ``b`` (cm, axis-aligned), with a doorway of width ``door`` (None: whole);
    returns its boxes and the doorway's centre (None)."""
    (ax, ay), (bx, by) = a, b
    length = math.hypot(bx - ax, by - ay)
    if door is None:
        return [wall_box(a, b, t)], None
    mid = rng.uniform(15.0 + door / 2, length - 15.0 - door / 2)
    ux, uy = (bx - ax) / length, (by - ay) / length
    d0, d1 = mid - door / 2, mid + door / 2
    walls = [wall_box(a, (ax + d0 * ux, ay + d0 * uy), t), wall_box((ax + d1 * ux, ay + d1 * uy), b, t)]
    return walls, (ax + mid * ux, ay + mid * uy)


def generate_office(
    seed: int, *, width: float = 600.0, height: float = 600.0, rooms=(3, 3), max_time_s: float = 300.0
) -> Arena:
    """A random office: ``rooms`` (rows, columns) of rooms split by thin walls at jittered lines, joined by
    doorways of :data:`OFFICE` ``door`` cm (every room reachable), 0-2 desks and posts in each room kept
    off the doorways, the start in one corner room and the goal in the opposite one.  Always solvable."""
    rng = np.random.default_rng(seed)
    rows, cols = rooms
    margin, t = KHEPERA3.radius_cm + 10.0, WALL_THICKNESS_CM
    for _ in range(200):
        xs = [0.0, *(width * (k + rng.uniform(-0.15, 0.15)) / cols for k in range(1, cols)), width]
        ys = [0.0, *(height * (k + rng.uniform(-0.15, 0.15)) / rows for k in range(1, rows)), height]
        doors = _room_doors(rng, rows, cols, OFFICE["extra_doors"])
        boxes, circles, openings = [], [], []
        for (r, c), (r2, c2) in _all_pairs(rows, cols):
            if c2 > c:  # the wall between columns c and c + 1, along x = xs[c + 1]
                a, b = (xs[c + 1], ys[r]), (xs[c + 1], ys[r + 1])
            else:
                a, b = (xs[c], ys[r + 1]), (xs[c + 1], ys[r + 1])
            door = rng.uniform(*OFFICE["door"]) if ((r, c), (r2, c2)) in doors else None
            walls, opening = _wall_with_door(rng, a, b, door, t)
            boxes += walls
            openings += [] if opening is None else [opening]
        for r in range(rows):
            for c in range(cols):
                for _k in range(int(rng.integers(OFFICE["furniture"][0], OFFICE["furniture"][1]))):
                    x, y = rng.uniform(xs[c] + 35, xs[c + 1] - 35), rng.uniform(ys[r] + 35, ys[r + 1] - 35)
                    if min((math.hypot(x - ox, y - oy) for ox, oy in openings), default=math.inf) < 80.0:
                        continue
                    if rng.random() < 0.6:
                        boxes.append(Box(x, y, *rng.uniform(*OFFICE["desk"], size=2), rng.choice([0.0, math.pi / 2])))
                    else:
                        circles.append(Circle(x, y, rng.uniform(*OFFICE["post"])))
        corner = int(rng.integers(4))  # the start's corner room; the goal's is the opposite one
        first_x, last_x = (xs[0] + 25, xs[1] - 25), (xs[-2] + 25, xs[-1] - 25)
        first_y, last_y = (ys[0] + 25, ys[1] - 25), (ys[-2] + 25, ys[-1] - 25)
        if corner & 1:
            first_x, last_x = last_x, first_x
        if corner & 2:
            first_y, last_y = last_y, first_y
        sx, sy, gx, gy = rng.uniform(*first_x), rng.uniform(*first_y), rng.uniform(*last_x), rng.uniform(*last_y)
        arena = Arena(
            name=f"office_{seed}",
            width=width,
            height=height,
            start=(sx, sy, rng.uniform(-math.pi, math.pi)),
            goal=(gx, gy, 5.0),
            circles=tuple(circles),
            boxes=tuple(boxes),
            max_time_s=max_time_s,
            source=f"generate_office(seed={seed})",
        )
        if solvable(arena, margin):
            return arena
    raise ArenaError(f"generate_office(seed={seed}): no solvable office in 200 tries")


def office_file(seed: int) -> str:
    """The text of the office arena file ``conf/env/office_{seed}.yaml``: the draw of :func:`generate_office`,
    after a header naming the command that writes it."""
    header = (
        f"A 6 m x 6 m office of rooms and doorways, drawn by sim.generate_office({seed}); written by\n"
        f"  python -c \"import sim.generate as g; print(g.office_file({seed}), end='')\" > conf/env/office_{seed}.yaml"
    )
    return arena_yaml(generate_office(seed), header)


def _all_pairs(rows: int, cols: int):
    """Every pair of neighbouring rooms (row, col), each once."""
    return [
        ((r, c), (r + dr, c + dc))
        for r in range(rows)
        for c in range(cols)
        for dr, dc in ((0, 1), (1, 0))
        if r + dr < rows and c + dc < cols
    ]
