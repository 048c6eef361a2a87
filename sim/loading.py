"""An arena from a file or a mapping, checked to be drivable: start and goal clear, the goal reachable.

Whether the goal can be reached by a robot of the given radius is checked by ``sim.planner.optimal_path``
when ``check_reachable`` is on (the default).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path

import yaml

from . import maps
from .arena import Arena, ArenaError, parse_arena
from .geometry import point_clearance
from .maps import with_map
from .planner import optimal_path
from .robot import KHEPERA3


def load_env(
    source,
    *,
    robot_radius_cm: float | None = None,
    check_reachable: bool = True,
    source_name: str = "<mapping>",
    map_dir=None,
) -> Arena:
    """Load an arena from a YAML file path or a mapping, and check it.

    ``source_name`` names a mapping in error messages (a file names itself).  A mapping's ``map`` is
    relative to ``map_dir`` (default: the working directory); a file's, to the file's folder.

    Checks: the format (unknown keys, missing fields, sizes > 0), start and
    goal inside the arena and clear of every static obstacle for a robot of
    ``robot_radius_cm`` (default: the Khepera III's), and, with
    ``check_reachable``, that a collision-free path to the goal exists.

    Raises
    ------
    ArenaError
        One line: file, entry, fault.
    """
    radius = KHEPERA3.radius_cm if robot_radius_cm is None else float(robot_radius_cm)
    if isinstance(source, Mapping):
        base = Path.cwd() if map_dir is None else Path(map_dir)
        data = with_map(dict(source), base, source_name) if "map" in source else source
        arena = parse_arena(data, source_name)
    else:
        path = os.fspath(source)
        try:
            with open(path, encoding="utf-8") as fh:
                data = yaml.safe_load(fh)
        except OSError as exc:
            raise ArenaError(f"{path}: cannot read: {exc.strerror}") from None
        except UnicodeDecodeError as exc:
            raise ArenaError(f"{path}: not UTF-8 text (byte {exc.start})") from None
        except yaml.YAMLError as exc:
            first = str(exc).strip().splitlines()
            raise ArenaError(f"{path}: not valid YAML: {first[0] if first else type(exc).__name__}") from None
        if not isinstance(data, Mapping):
            raise ArenaError(f"{path}: expected a mapping at the top level")
        if "map" in data:  # an occupancy grid's file beside the arena file
            data = with_map(data, Path(path).parent, path)
        arena = parse_arena(data, path)
    for label, (x, y) in (("start", arena.start[:2]), ("goal", arena.goal[:2])):
        if not (0 < x < arena.width and 0 < y < arena.height):
            raise ArenaError(
                f"{arena.source}: {label} ({x:g}, {y:g}) is outside the arena "
                f"[0, {arena.width:g}] x [0, {arena.height:g}]"
            )
    clearance, which = point_clearance(arena, *arena.start[:2])
    if clearance < radius:
        raise ArenaError(
            f"{arena.source}: start ({arena.start[0]:g}, {arena.start[1]:g}) is inside or within the robot's "
            f"radius ({radius:g} cm) of {which}"
        )
    clearance, which = point_clearance(arena, *arena.goal[:2])
    if clearance < 0:
        raise ArenaError(f"{arena.source}: goal ({arena.goal[0]:g}, {arena.goal[1]:g}) is inside {which}")
    if check_reachable:
        optimal_path(arena, robot_radius_cm=radius)  # raises ArenaError when unreachable
    return arena


def movingai_suite(scen_path, cell_cm: float, count: int | None = None, max_time_s: float = 300.0) -> list:
    """The first ``count`` scenarios (all when None) of a MovingAI ``.scen`` file as arenas on its map (cells of
    ``cell_cm``), each from its start cell's centre heading to its goal cell's centre (a 5 cm goal)."""
    map_path, scenarios = maps.read_movingai_scenarios(scen_path)
    grid = maps.read_movingai(map_path, cell_cm)
    rows = grid.cells.shape[0]
    width, height = grid.size_cm
    obstacles = [{"type": "box", "x": b.x, "y": b.y, "w": b.w, "h": b.h} for b in maps.grid_boxes(grid)]
    arenas = []
    for i, (sx, sy, gx, gy) in enumerate(scenarios[:count]):
        start = ((sx + 0.5) * grid.cell_cm, (rows - sy - 0.5) * grid.cell_cm)
        goal = ((gx + 0.5) * grid.cell_cm, (rows - gy - 0.5) * grid.cell_cm)
        heading = math.degrees(math.atan2(goal[1] - start[1], goal[0] - start[0]))
        data = {
            "name": f"{map_path.stem}_{i}",
            "arena": {"width": width, "height": height},
            "start": {"x": start[0], "y": start[1], "heading_deg": heading},
            "goal": {"x": goal[0], "y": goal[1], "radius": 5.0},
            "obstacles": obstacles,
            "max_time_s": max_time_s,
        }
        arenas.append(load_env(data, source_name=f"{scen_path}: scenario {i}"))
    return arenas
