"""Arenas for jobs: the job's own (the ``env`` group), named ones on Hydra's search path, a folder's."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

from sim import Arena, ArenaError, load_env
from sim.loading import movingai_suite
from sim.maps import is_ros_map

from .errors import ConfigError

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"


def job_arena(env) -> Arena:
    """The arena of the job's ``env`` config (one line naming the fault if it is bad)."""
    data = {k: v for k, v in asdict(env).items() if v is not None}
    try:
        return load_env(data, source_name=f"env {env.name!r}", map_dir=CONF_DIR / "env")
    except ArenaError as error:
        raise ConfigError(str(error)) from None


def named_arena(name: str, conf_dirs=(CONF_DIR,)) -> Arena:
    """The arena file ``env/NAME.yaml`` of the first config directory that has one (Hydra's search path)."""
    for conf_dir in conf_dirs:
        path = Path(conf_dir) / "env" / f"{name}.yaml"
        if path.exists():
            try:
                return load_env(path)
            except ArenaError as error:
                raise ConfigError(str(error)) from None
    known = sorted({p.stem for d in conf_dirs for p in (Path(d) / "env").glob("*.yaml")})
    raise ConfigError(f"unknown arena {name!r} (known: {', '.join(known)})")


def arena_description(arena: Arena) -> dict:
    """What identifies an arena's content, for cache keys."""
    return {
        "name": arena.name,
        "size": [arena.width, arena.height],
        "start": list(arena.start),
        "goal": list(arena.goal),
        "circles": arena.circle_array().round(6).tolist(),
        "boxes": arena.box_array().round(6).tolist(),
        "moving": [[m.r, list(map(list, m.waypoints)), m.speed, m.mode] for m in arena.moving],
    }


def folder_suite(folder: str) -> list[Arena]:
    """Every arena file (``*.yaml``, ``*.yml``; not the ROS maps beside them) in ``folder``, by file name: a
    suite of the user's own arenas."""
    path = Path(folder).expanduser()
    if not path.is_dir():
        raise ConfigError(f"suite.dir={folder}: no such folder")
    files = sorted(p for p in path.iterdir() if p.suffix in (".yaml", ".yml") and p.is_file() and not is_ros_map(p))
    if not files:
        raise ConfigError(f"suite.dir={folder}: no arena files (*.yaml) in it")
    arenas = []
    for file in files:
        try:
            arenas.append(load_env(file))
        except ArenaError as error:
            raise ConfigError(str(error)) from None
    return arenas


def scenario_suite(scen: str, cell_cm: float, count: int) -> list[Arena]:
    """The first ``count`` scenarios of a MovingAI ``.scen`` file on its map (``sim.loading.movingai_suite``)."""
    try:
        return movingai_suite(Path(scen).expanduser(), cell_cm, count)
    except ArenaError as error:
        raise ConfigError(str(error)) from None
