"""Arenas: the YAML format of docs/simulation.md, loaded and checked.

Units: cm, s, degrees in files; radians inside.  An arena is a rectangle
[0, width] x [0, height] enclosed by walls, a start pose, a goal disc, static
obstacles (circles, rotated boxes, thick walls) and moving circles that
follow waypoints (``pingpong``: back and forth; ``loop``: around and back to
the first point).

Every fault in the format fails in ``parse_arena`` with one line naming the
source, the entry and the fault; ``sim.loading.load_env`` reads a file and
checks that a robot can drive it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Mapping

import numpy as np
import yaml


class ArenaError(ValueError):
    """A bad arena file or mapping; the message names the source, entry and fault."""


@dataclass(frozen=True)
class Circle:
    x: float
    y: float
    r: float


@dataclass(frozen=True)
class Box:
    """A rectangle: centre (x, y), size w x h, rotated by ``angle`` rad about its centre."""

    x: float
    y: float
    w: float
    h: float
    angle: float = 0.0


@dataclass(frozen=True)
class MovingCircle:
    """A circle moving at constant ``speed`` (cm/s) along its waypoints, from the first."""

    r: float
    waypoints: tuple[tuple[float, float], ...]  # cm
    speed: float  # cm/s
    mode: str  # "pingpong" or "loop"

    def path(self) -> np.ndarray:
        """The closed polyline the obstacle travels once per period, (M, 2)."""
        pts = np.asarray(self.waypoints, dtype=np.float64)
        if self.mode == "loop":
            return np.vstack([pts, pts[:1]])
        return np.vstack([pts, pts[-2::-1]])

    @cached_property
    def _track(self):
        """The path and the distance along it at each vertex, computed once."""
        pts = self.path()
        seg = np.diff(pts, axis=0)
        return pts, np.concatenate([[0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])

    def position(self, t_s) -> np.ndarray:
        """Centre at time(s) ``t_s`` (scalar or (T,)), shape (..., 2) cm."""
        pts, cum = self._track
        period = cum[-1]
        t = np.asarray(t_s, dtype=np.float64)
        s = np.mod(t * self.speed, period) if period > 0 else np.zeros_like(t)
        return np.stack([np.interp(s, cum, pts[:, 0]), np.interp(s, cum, pts[:, 1])], axis=-1)


@dataclass(frozen=True)
class Arena:
    """A loaded arena (cm, s, rad)."""

    name: str
    width: float
    height: float
    start: tuple[float, float, float]  # x, y, heading (rad)
    goal: tuple[float, float, float]  # x, y, radius
    circles: tuple[Circle, ...] = ()
    boxes: tuple[Box, ...] = ()  # walls are stored as boxes
    moving: tuple[MovingCircle, ...] = ()
    max_time_s: float = 60.0
    source: str = "<mapping>"
    figure: str = ""  # the paper figure it reproduces, if any
    notes: str = ""

    def circle_array(self) -> np.ndarray:
        """Static circles as (Nc, 3): x, y, r."""
        return np.array([[c.x, c.y, c.r] for c in self.circles], dtype=np.float64).reshape(-1, 3)

    def box_array(self) -> np.ndarray:
        """Static boxes (walls included) as (Nb, 5): x, y, half width, half height, angle (rad)."""
        return np.array([[b.x, b.y, b.w / 2, b.h / 2, b.angle] for b in self.boxes], dtype=np.float64).reshape(-1, 5)


_TOP_KEYS = {"name", "arena", "start", "goal", "obstacles", "moving", "max_time_s", "figure", "notes"}
_OBSTACLE_KEYS = {
    "circle": {"type", "x", "y", "r"},
    "box": {"type", "x", "y", "w", "h", "angle_deg"},
    "wall": {"type", "from", "to", "thickness"},
}
_OPTIONAL = {"angle_deg", "thickness"}
_MOVING_KEYS = {"type", "r", "waypoints", "speed", "mode"}


def _number(where: str, value, *, positive=False, nonnegative=False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ArenaError(f"{where}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ArenaError(f"{where}: must be finite, got {value}")
    if positive and value <= 0:
        raise ArenaError(f"{where}: must be > 0, got {value:g}")
    if nonnegative and value < 0:
        raise ArenaError(f"{where}: must be >= 0, got {value:g}")
    return value


def _point(where: str, value) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ArenaError(f"{where}: expected a point [x, y], got {value!r}")
    return _number(f"{where}[0]", value[0]), _number(f"{where}[1]", value[1])


def _mapping(where: str, value, keys: set[str], required: set[str]) -> Mapping:
    if not isinstance(value, Mapping):
        raise ArenaError(f"{where}: expected a mapping, got {value!r}")
    unknown = set(value) - keys
    if unknown:
        raise ArenaError(f"{where}: unknown key(s) {sorted(map(str, unknown))}; allowed: {sorted(keys)}")
    missing = required - set(value)
    if missing:
        raise ArenaError(f"{where}: missing field(s) {sorted(missing)}")
    return value


def wall_box(start, end, thickness: float) -> Box:
    """A thick wall from ``start`` to ``end`` as a box (square ends)."""
    (x0, y0), (x1, y1) = start, end
    length = math.hypot(x1 - x0, y1 - y0)
    return Box((x0 + x1) / 2, (y0 + y1) / 2, length, thickness, math.atan2(y1 - y0, x1 - x0))


def box_polygon(b):
    """A box (centre, width, height, angle) as its rotated shapely rectangle."""
    import shapely
    from shapely.geometry import box as shapely_box

    rect = shapely_box(-b.w / 2, -b.h / 2, b.w / 2, b.h / 2)
    rect = shapely.affinity.rotate(rect, b.angle, origin=(0, 0), use_radians=True)
    return shapely.affinity.translate(rect, b.x, b.y)


def _require_inside(where: str, width: float, height: float, obstacle) -> None:
    """Refuse an obstacle with no part inside the arena: it would load, and nothing would ever meet it."""
    from shapely.geometry import LineString, Point
    from shapely.geometry import box as shapely_box

    if isinstance(obstacle, Circle):
        shape = Point(obstacle.x, obstacle.y).buffer(obstacle.r)
    elif isinstance(obstacle, Box):
        shape = box_polygon(obstacle)
    else:  # a moving circle: its whole track
        shape = LineString(obstacle.waypoints).buffer(obstacle.r)
    if not shape.intersection(shapely_box(0.0, 0.0, width, height)).area > 0.0:
        raise ArenaError(f"{where}: lies wholly outside the arena [0, {width:g}] x [0, {height:g}]")


def parse_arena(data: Mapping[str, Any], source: str = "<mapping>") -> Arena:
    """Build an :class:`Arena` from a mapping in the file format; geometry checked."""
    src = source
    top = _mapping(src, data, _TOP_KEYS, {"name", "arena", "start", "goal"})
    size = _mapping(f"{src}: arena", top["arena"], {"width", "height"}, {"width", "height"})
    width = _number(f"{src}: arena.width", size["width"], positive=True)
    height = _number(f"{src}: arena.height", size["height"], positive=True)
    st = _mapping(f"{src}: start", top["start"], {"x", "y", "heading_deg"}, {"x", "y"})
    start = (
        _number(f"{src}: start.x", st["x"]),
        _number(f"{src}: start.y", st["y"]),
        math.radians(_number(f"{src}: start.heading_deg", st.get("heading_deg", 0.0))),
    )
    gl = _mapping(f"{src}: goal", top["goal"], {"x", "y", "radius"}, {"x", "y"})
    goal = (
        _number(f"{src}: goal.x", gl["x"]),
        _number(f"{src}: goal.y", gl["y"]),
        _number(f"{src}: goal.radius", gl.get("radius", 5.0), positive=True),
    )
    circles, boxes, moving = [], [], []
    for i, ob in enumerate(_list(src, top, "obstacles")):
        where = f"{src}: obstacles[{i}]"
        shape = _obstacle(where, ob)
        (circles if isinstance(shape, Circle) else boxes).append(shape)
        _require_inside(where, width, height, shape)
    for i, mv in enumerate(_list(src, top, "moving")):
        where = f"{src}: moving[{i}]"
        moving.append(_mover(where, mv))
        _require_inside(where, width, height, moving[-1])
    return Arena(
        name=str(top["name"]),
        width=width,
        height=height,
        start=start,
        goal=goal,
        circles=tuple(circles),
        boxes=tuple(boxes),
        moving=tuple(moving),
        max_time_s=_number(f"{src}: max_time_s", top.get("max_time_s", 60.0), positive=True),
        source=src,
        figure=str(top.get("figure", "")),
        notes=str(top.get("notes", "")),
    )


def _list(src: str, top: Mapping, key: str) -> list:
    """The entries under ``key`` (none when it is missing or empty)."""
    entries = top.get(key) or []
    if not isinstance(entries, list):
        raise ArenaError(f"{src}: {key}: expected a list, got {entries!r}")
    return entries


def _obstacle(where: str, ob) -> Circle | Box:
    """One entry of ``obstacles``: a circle, a box, or a wall (as its box)."""
    if not isinstance(ob, Mapping) or not isinstance(ob.get("type"), str) or ob["type"] not in _OBSTACLE_KEYS:
        raise ArenaError(f"{where}: 'type' must be one of {sorted(_OBSTACLE_KEYS)}, got {ob!r}")
    keys = _OBSTACLE_KEYS[ob["type"]]
    _mapping(where, ob, keys, keys - _OPTIONAL)
    if ob["type"] == "circle":
        return Circle(
            _number(f"{where}.x", ob["x"]),
            _number(f"{where}.y", ob["y"]),
            _number(f"{where}.r", ob["r"], positive=True),
        )
    if ob["type"] == "box":
        return Box(
            _number(f"{where}.x", ob["x"]),
            _number(f"{where}.y", ob["y"]),
            _number(f"{where}.w", ob["w"], positive=True),
            _number(f"{where}.h", ob["h"], positive=True),
            math.radians(_number(f"{where}.angle_deg", ob.get("angle_deg", 0.0))),
        )
    a, b = _point(f"{where}.from", ob["from"]), _point(f"{where}.to", ob["to"])
    thickness = _number(f"{where}.thickness", ob.get("thickness", 2.0), positive=True)
    if a == b:
        raise ArenaError(f"{where}: a wall needs two different end points")
    return wall_box(a, b, thickness)


def _mover(where: str, mv) -> MovingCircle:
    """One entry of ``moving``: a circle on its waypoints."""
    _mapping(where, mv, _MOVING_KEYS, _MOVING_KEYS - {"mode", "type"})
    if mv.get("type", "circle") != "circle":
        raise ArenaError(f"{where}: only moving circles are supported, got type {mv.get('type')!r}")
    mode = mv.get("mode", "pingpong")
    if mode not in ("pingpong", "loop"):
        raise ArenaError(f"{where}.mode: must be 'pingpong' or 'loop', got {mode!r}")
    pts = mv["waypoints"]
    if not isinstance(pts, list) or len(pts) < 2:
        raise ArenaError(f"{where}.waypoints: need at least two points")
    waypoints = tuple(_point(f"{where}.waypoints[{k}]", p) for k, p in enumerate(pts))
    speed = _number(f"{where}.speed", mv["speed"], nonnegative=True)
    return MovingCircle(_number(f"{where}.r", mv["r"], positive=True), waypoints, speed, mode)


def arena_mapping(arena: Arena, digits: int = 2) -> dict:
    """The file format's mapping of ``arena`` (the inverse of :func:`parse_arena`, its walls as boxes), each
    number rounded to ``digits`` decimals (cm, deg, s)."""

    def r(value):
        return round(float(value), digits)

    mapping = {
        "name": arena.name,
        "arena": {"width": r(arena.width), "height": r(arena.height)},
        "start": {"x": r(arena.start[0]), "y": r(arena.start[1]), "heading_deg": r(math.degrees(arena.start[2]))},
        "goal": {"x": r(arena.goal[0]), "y": r(arena.goal[1]), "radius": r(arena.goal[2])},
        "obstacles": [{"type": "circle", "x": r(c.x), "y": r(c.y), "r": r(c.r)} for c in arena.circles]
        + [
            {"type": "box", "x": r(b.x), "y": r(b.y), "w": r(b.w), "h": r(b.h), "angle_deg": r(math.degrees(b.angle))}
            for b in arena.boxes
        ],
        "max_time_s": r(arena.max_time_s),
    }
    if arena.moving:
        mapping["moving"] = [
            {"r": r(m.r), "waypoints": [[r(x), r(y)] for x, y in m.waypoints], "speed": r(m.speed), "mode": m.mode}
            for m in arena.moving
        ]
    for key in ("figure", "notes"):
        if getattr(arena, key):
            mapping[key] = getattr(arena, key)
    return mapping


def arena_yaml(arena: Arena, header: str = "") -> str:
    """``arena`` as the text of an arena file (:func:`arena_mapping`), after ``header`` as comment lines."""
    lines = "".join(f"# {line}\n" for line in header.splitlines())
    return lines + yaml.safe_dump(arena_mapping(arena), sort_keys=False, default_flow_style=None, width=110)
