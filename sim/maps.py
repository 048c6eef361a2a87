"""Occupancy grids from the field's map files: ROS ``map_server`` / nav2 maps (read and written) and
MovingAI ``.map`` grids (read), and the boxes an arena holds for a grid's occupied cells.

A grid's ``cells`` (H, W) hold ``FREE``, ``OCCUPIED`` or ``UNKNOWN``; row 0 is the lowest y (an image's
bottom row) and column 0 the lowest x.  ``origin_m`` is the map-frame position of the lower-left cell's
corner, as ROS gives it; an arena made from the grid puts that corner at its (0, 0), in cm.

ROS maps are read as ``map_server`` documents them: the image (PGM or PNG, read by Pillow; colour
averaged over its channels) gives each pixel ``x`` an occupancy ``p = (255 - x) / 255``, or ``x / 255``
when ``negate``; ``trinary`` (the default) makes ``p > occupied_thresh`` occupied, ``p < free_thresh``
free and the rest unknown; ``scale`` does the same and makes a pixel with any transparency unknown (the
lab keeps three classes, so a scale value between the thresholds is unknown too); ``raw`` reads ``x``
itself as the occupancy in percent, 101 and above unknown, classed by the same thresholds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from .arena import ArenaError, Box

FREE, OCCUPIED, UNKNOWN = 0, 1, -1
MODES = ("trinary", "scale", "raw")
ROS_KEYS = {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"}
# MovingAI's terrain: '.' and 'G' ground, 'S' swamp (passable from ground); '@' and 'O' out of bounds,
# 'T' trees, 'W' water (not passable from ground): obstacles to a ground robot
MOVINGAI_PASSABLE, MOVINGAI_BLOCKED = set(".GS"), set("@OTW")


@dataclass(frozen=True)
class OccupancyGrid:
    """``cells`` (H, W) int8 of FREE / OCCUPIED / UNKNOWN, ``resolution_m`` (m per cell), ``origin_m``
    (x, y, yaw: the lower-left cell's corner in the map frame, m, m, rad), ``source`` (the file)."""

    cells: np.ndarray
    resolution_m: float
    origin_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    source: str = "<grid>"

    @property
    def cell_cm(self) -> float:
        """A cell's side in cm (to the nanometre: 0.2 m is 20 cm, not 20.000000000000004)."""
        return round(self.resolution_m * 100.0, 7)

    @property
    def size_cm(self) -> tuple[float, float]:
        """(width, height) of the grid in cm."""
        rows, columns = self.cells.shape
        return columns * self.cell_cm, rows * self.cell_cm

    def to_arena_cm(self, x_m: float, y_m: float) -> tuple[float, float]:
        """A map-frame point (m) in the arena's frame (cm from the lower-left corner; the yaw is ignored,
        as most of ROS ignores it)."""
        return (x_m - self.origin_m[0]) * 100.0, (y_m - self.origin_m[1]) * 100.0


def _fail(path, key: str, fault: str):
    raise ArenaError(f"{path}: {key}: {fault}")


def _number(path, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        _fail(path, key, f"expected a finite number, got {value!r}")
    return float(value)


def read_ros_map(path) -> OccupancyGrid:
    """The grid a ``map_server`` YAML file describes (module docstring); ArenaError names the file, the key
    and the fault for a missing or unreadable image, bad thresholds, an unknown mode or a bad origin."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as error:
        raise ArenaError(f"{path}: cannot read the map file ({str(error).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise ArenaError(f"{path}: expected a mapping of map_server keys")
    for key in sorted(set(data) - ROS_KEYS):
        _fail(path, key, f"not a map_server key (expected some of {sorted(ROS_KEYS)})")
    for key in ("image", "resolution", "origin"):
        if key not in data:
            _fail(path, key, "missing")
    resolution = _number(path, "resolution", data["resolution"])
    occupied = _number(path, "occupied_thresh", data.get("occupied_thresh", 0.65))
    free = _number(path, "free_thresh", data.get("free_thresh", 0.196))
    if resolution <= 0:
        _fail(path, "resolution", f"must be > 0 m per pixel, got {resolution:g}")
    if not 0 <= free < occupied <= 1:
        _fail(path, "free_thresh", f"must satisfy 0 <= free_thresh < occupied_thresh <= 1, got {free:g}, {occupied:g}")
    mode = data.get("mode", "trinary")
    if mode not in MODES:
        _fail(path, "mode", f"must be one of {list(MODES)}, got {mode!r}")
    origin = data["origin"]
    if not isinstance(origin, list) or len(origin) != 3:
        _fail(path, "origin", f"expected [x, y, yaw], got {origin!r}")
    origin = tuple(_number(path, "origin", v) for v in origin)
    negate = data.get("negate", 0)
    if negate not in (0, 1, True, False):
        _fail(path, "negate", f"expected 0 or 1, got {negate!r}")
    pixels, alpha = _image(path, data["image"])
    cells = _classify(pixels, alpha, mode=mode, negate=bool(negate), occupied=occupied, free=free)
    return OccupancyGrid(np.flipud(cells), resolution, origin, str(path))


def _image(path: Path, name) -> tuple[np.ndarray, np.ndarray | None]:
    """The image's grey levels (H, W) 0..255 (colour averaged over its channels) and its alpha (H, W), or
    None when it has none."""
    from PIL import Image, UnidentifiedImageError

    if not isinstance(name, str) or not name:
        _fail(path, "image", f"expected a file name, got {name!r}")
    image_path = path.parent / name
    try:
        with Image.open(image_path) as image:
            if image.mode not in ("1", "L", "LA", "P", "PA", "RGB", "RGBA"):
                _fail(path, "image", f"{image_path}: expected 8-bit grey or colour, got Pillow mode {image.mode}")
            has_alpha = "A" in image.mode or "transparency" in image.info
            rgba = np.asarray(image.convert("RGBA"), dtype=np.float64)
    except FileNotFoundError:
        _fail(path, "image", f"no such file {image_path}")
    except (OSError, UnidentifiedImageError) as error:
        _fail(path, "image", f"{image_path} is not an image Pillow reads ({error})")
    return np.rint(rgba[..., :3].mean(axis=-1)), rgba[..., 3] if has_alpha else None


def _classify(pixels, alpha, *, mode: str, negate: bool, occupied: float, free: float) -> np.ndarray:
    """Each pixel's class (top row first) by ``map_server``'s rules (module docstring)."""
    if mode == "raw":
        p = pixels / 100.0
        unknown = pixels >= 101
    else:
        p = pixels / 255.0 if negate else (255.0 - pixels) / 255.0
        unknown = np.zeros(pixels.shape, dtype=bool)
        if mode == "scale" and alpha is not None:
            unknown = alpha < 255
    cells = np.full(pixels.shape, UNKNOWN, dtype=np.int8)
    cells[p > occupied] = OCCUPIED
    cells[p < free] = FREE
    cells[unknown] = UNKNOWN
    return cells


def write_ros_map(grid: OccupancyGrid, yaml_path) -> Path:
    """Write ``grid`` as a ``map_server`` pair: a trinary PGM beside ``yaml_path`` (free 254, occupied 0,
    unknown 205, as ROS's ``map_saver`` writes them, with its thresholds 0.65 and 0.196) and the YAML
    naming it.  Returns the YAML's path."""
    from PIL import Image

    yaml_path = Path(yaml_path)
    yaml_path.parent.mkdir(parents=True, exist_ok=True)
    image_path = yaml_path.with_suffix(".pgm")
    shades = np.full(grid.cells.shape, 205, dtype=np.uint8)
    shades[grid.cells == FREE] = 254
    shades[grid.cells == OCCUPIED] = 0
    Image.fromarray(np.flipud(shades), mode="L").save(image_path)
    meta = {
        "image": image_path.name,
        "resolution": float(grid.resolution_m),
        "origin": [float(v) for v in grid.origin_m],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,  # ROS map_saver's: 205 (p = 0.196) reads back unknown
        "mode": "trinary",
    }
    yaml_path.write_text(yaml.safe_dump(meta, sort_keys=False))
    return yaml_path


def read_movingai(path, cell_cm: float) -> OccupancyGrid:
    """A MovingAI ``.map`` grid (``type octile``, ``height``, ``width``, ``map``, then its rows, the top row
    first) with cells of ``cell_cm``: ``.``, ``G`` and ``S`` free, ``@``, ``O``, ``T`` and ``W`` occupied."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise ArenaError(f"{path}: cannot read the map file ({error})") from None
    header = {}
    for line in lines[:4]:
        key, _, value = line.strip().partition(" ")
        header[key] = value.strip()
    if list(header) != ["type", "height", "width", "map"]:
        raise ArenaError(f"{path}: header: expected 'type', 'height', 'width', 'map' lines, got {list(header)}")
    if not (header["height"].isdigit() and header["width"].isdigit()):
        _fail(path, "height", f"height and width must be whole numbers, got {header['height']!r}, {header['width']!r}")
    height, width = int(header["height"]), int(header["width"])
    rows = [line.rstrip("\r") for line in lines[4 : 4 + height]]
    if len(rows) != height or any(len(row) != width for row in rows):
        _fail(path, "map", f"expected {height} rows of {width} cells")
    strange = set("".join(rows)) - MOVINGAI_PASSABLE - MOVINGAI_BLOCKED
    if strange:
        _fail(path, "map", f"unknown terrain {sorted(strange)} (MovingAI's are . G S @ O T W)")
    cells = np.array([[OCCUPIED if c in MOVINGAI_BLOCKED else FREE for c in row] for row in rows], dtype=np.int8)
    if not cell_cm > 0:
        _fail(path, "cell_cm", f"must be > 0, got {cell_cm!r}")
    return OccupancyGrid(np.flipud(cells), cell_cm / 100.0, (0.0, 0.0, 0.0), str(path))


def grid_boxes(grid: OccupancyGrid, *, unknown_is_obstacle: bool = True) -> list[Box]:
    """The blocked cells (occupied, and unknown unless ``unknown_is_obstacle`` is off) as axis-aligned boxes in
    the arena's frame (cm): each row's runs of blocked cells, a run merged with the same run of the rows
    above it, so a grid of walls and rooms becomes a few boxes, not a box a cell."""
    blocked = (grid.cells == OCCUPIED) | ((grid.cells == UNKNOWN) if unknown_is_obstacle else False)
    cell = grid.cell_cm
    open_runs: dict[tuple[int, int], int] = {}  # (first column, last column) -> the row it began in
    boxes = []
    for row in range(blocked.shape[0] + 1):
        runs = set(_runs(blocked[row])) if row < blocked.shape[0] else set()
        for run in [r for r in open_runs if r not in runs]:
            first_row = open_runs.pop(run)
            (a, b), rows = run, row - first_row
            boxes.append(Box((a + b + 1) / 2 * cell, (first_row + rows / 2) * cell, (b - a + 1) * cell, rows * cell))
        for run in runs:
            open_runs.setdefault(run, row)
    return sorted(boxes, key=lambda box: (box.y, box.x))


def _runs(row: np.ndarray) -> list[tuple[int, int]]:
    """The (first, last) columns of each run of True in ``row``."""
    padded = np.concatenate([[False], row, [False]])
    edges = np.flatnonzero(padded[1:] != padded[:-1])
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2])]


ARENA_KEYS = {"map", "map_unknown", "cell_cm"}  # what an arena file adds to name a map


def is_ros_map(path) -> bool:
    """Whether the YAML file ``path`` is a ``map_server`` file (it names an ``image`` and holds nothing else
    but map_server keys), not an arena."""
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return False
    return isinstance(data, dict) and "image" in data and set(data) <= ROS_KEYS


def with_map(data: dict, base: Path, source: str) -> dict:
    """An arena file's mapping with its ``map`` (a ROS map YAML, or a MovingAI ``.map`` with ``cell_cm``,
    relative to ``base``) made plain: the grid's blocked cells appended to ``obstacles`` as boxes
    (``map_unknown: free`` leaves unknown cells free), the arena's size the grid's unless given, and a
    ``start`` or ``goal`` given in the map's frame (``frame: map``, ``x_m``, ``y_m``, ``heading_deg`` /
    ``radius_m``) in the arena's (cm)."""
    name = data["map"]
    if not isinstance(name, str) or not name:
        raise ArenaError(f"{source}: map: expected a map file name, got {name!r}")
    unknown = data.get("map_unknown", "obstacle")
    if unknown not in ("obstacle", "free"):
        raise ArenaError(f"{source}: map_unknown: must be 'obstacle' or 'free', got {unknown!r}")
    path = base / name
    if path.suffix == ".map":
        if "cell_cm" not in data:
            raise ArenaError(f"{source}: cell_cm: a MovingAI map needs its cell size in cm")
        grid = read_movingai(path, data["cell_cm"])
    else:
        grid = read_ros_map(path)
    plain = {k: v for k, v in data.items() if k not in ARENA_KEYS}
    width, height = grid.size_cm
    plain.setdefault("arena", {"width": width, "height": height})
    boxes = grid_boxes(grid, unknown_is_obstacle=unknown == "obstacle")
    plain["obstacles"] = list(plain.get("obstacles") or []) + [
        {"type": "box", "x": b.x, "y": b.y, "w": b.w, "h": b.h} for b in boxes
    ]
    for key, extra in (("start", "heading_deg"), ("goal", "radius_m")):
        plain[key] = _in_arena_frame(plain.get(key), grid, key, extra, source)
    return plain


def _in_arena_frame(point, grid: OccupancyGrid, key: str, extra: str, source: str):
    """A start or goal given in the map's frame (m) in the arena's (cm); any other passes through."""
    if not isinstance(point, dict) or point.get("frame") != "map":
        return point
    allowed = {"frame", "x_m", "y_m", extra}
    if set(point) - allowed or not {"x_m", "y_m"} <= set(point):
        raise ArenaError(f"{source}: {key}: in the map's frame it takes {sorted(allowed)}, got {sorted(point)}")
    for name in set(point) - {"frame"}:
        _number(source, f"{key}.{name}", point[name])
    x, y = grid.to_arena_cm(point["x_m"], point["y_m"])
    if extra == "radius_m":
        return {"x": x, "y": y, "radius": point.get("radius_m", 0.05) * 100.0}
    return {"x": x, "y": y, "heading_deg": point.get("heading_deg", 0.0)}


def rasterize(arena, cell_cm: float) -> OccupancyGrid:
    """The arena's static obstacles as a grid of ``cell_cm`` cells over [0, width] x [0, height] (its origin
    at the map frame's (0, 0)): a cell is occupied when its centre lies in an obstacle, so each edge moves
    by half a cell at most.  ValueError unless a cell is narrower than the thinnest obstacle (which could
    otherwise fall between two centres).  Moving obstacles are not part of it."""
    import shapely

    from .arena import box_polygon

    thinnest = min([2 * c.r for c in arena.circles] + [min(b.w, b.h) for b in arena.boxes], default=np.inf)
    if not (np.isfinite(cell_cm) and 0 < cell_cm < thinnest):
        raise ValueError(f"cell_cm must be > 0 and below the thinnest obstacle ({thinnest:g} cm), got {cell_cm!r}")
    columns, rows = int(np.ceil(arena.width / cell_cm - 1e-9)), int(np.ceil(arena.height / cell_cm - 1e-9))
    centres_x, centres_y = (np.arange(columns) + 0.5) * cell_cm, (np.arange(rows) + 0.5) * cell_cm
    occupied = np.zeros((rows, columns), dtype=bool)
    turned = []
    for b in arena.boxes:  # an axis-aligned box fills the cells whose centres lie strictly inside it
        quarter = b.angle / (math.pi / 2)
        if quarter != round(quarter):
            turned.append(b)
            continue
        w, h = (b.w, b.h) if round(quarter) % 2 == 0 else (b.h, b.w)
        i0, i1 = np.searchsorted(centres_y, b.y - h / 2, side="right"), np.searchsorted(centres_y, b.y + h / 2)
        j0, j1 = np.searchsorted(centres_x, b.x - w / 2, side="right"), np.searchsorted(centres_x, b.x + w / 2)
        occupied[i0:i1, j0:j1] = True
    x, y = np.meshgrid(centres_x, centres_y)
    shapes = [shapely.Point(c.x, c.y).buffer(c.r, quad_segs=64) for c in arena.circles]
    shapes += [box_polygon(b) for b in turned]
    for shape in shapes:
        occupied |= shapely.contains_xy(shape, x, y)
    grid = np.where(occupied, OCCUPIED, FREE).astype(np.int8)
    return OccupancyGrid(grid, cell_cm / 100.0, (0.0, 0.0, 0.0), arena.source)


def export_arena(arena, folder, cell_cm: float = 1.0) -> tuple[Path, Path]:
    """Write ``arena`` into ``folder`` as a ROS map pair (``<name>.yaml``, ``<name>.pgm``: :func:`rasterize`,
    :func:`write_ros_map`) that RViz or nav2 opens, and an arena file (``<name>_arena.yaml``) naming it,
    start and goal in the map's frame, the moving obstacles and time limit kept.  Returns both paths."""
    folder = Path(folder)
    map_path = write_ros_map(rasterize(arena, cell_cm), folder / f"{arena.name}.yaml")
    heading = float(np.degrees(arena.start[2]))
    data = {
        "name": arena.name,
        "map": map_path.name,
        "start": {"frame": "map", "x_m": arena.start[0] / 100.0, "y_m": arena.start[1] / 100.0, "heading_deg": heading},
        "goal": {
            "frame": "map",
            "x_m": arena.goal[0] / 100.0,
            "y_m": arena.goal[1] / 100.0,
            "radius_m": arena.goal[2] / 100.0,
        },
        "max_time_s": float(arena.max_time_s),
    }
    if arena.moving:
        data["moving"] = [
            {"type": "circle", "r": m.r, "waypoints": [list(p) for p in m.waypoints], "speed": m.speed, "mode": m.mode}
            for m in arena.moving
        ]
    arena_path = folder / f"{arena.name}_arena.yaml"
    arena_path.write_text(yaml.safe_dump(data, sort_keys=False))
    return map_path, arena_path


def read_movingai_scenarios(path) -> tuple[Path, list[tuple[int, int, int, int]]]:
    """A MovingAI ``.scen`` file (``version 1``, then one line a scenario: bucket, map, width, height, start
    x, start y, goal x, goal y, optimal length; x a column, y a row from the top): (its map's path, relative to
    the ``.scen`` file, and each scenario's (start x, start y, goal x, goal y) in cells)."""
    path = Path(path)
    try:
        lines = [line for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]
    except (OSError, UnicodeDecodeError) as error:
        raise ArenaError(f"{path}: cannot read the scenario file ({error})") from None
    if not lines or not lines[0].startswith("version"):
        raise ArenaError(f"{path}: version: the first line must be 'version 1'")
    maps, scenarios = set(), []
    for number, line in enumerate(lines[1:], start=2):
        fields = line.split("\t") if "\t" in line else line.split()
        if len(fields) != 9 or not all(f.isdigit() for f in fields[4:8]):
            raise ArenaError(f"{path}: line {number}: expected 9 fields, start and goal whole cells, got {line!r}")
        maps.add(fields[1])
        scenarios.append(tuple(int(f) for f in fields[4:8]))
    if len(maps) != 1:
        raise ArenaError(f"{path}: map: the scenarios name {len(maps)} maps ({sorted(maps)[:3]}); one is read")
    return path.parent / Path(maps.pop()).name, scenarios
