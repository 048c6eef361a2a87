"""Arenas for jobs: the job's own (the ``env`` group), named ones on Hydra's search path, generated pools, starts."""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from sim import KHEPERA3, LEVELS, Arena, ArenaError, generate_suite, load_env
from sim.geometry import point_clearance

from .errors import ConfigError

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"

# Seeds of generated pools, kept apart so tuning, validation and the held-out suite never share an arena.
TRAINING_SEED, VALIDATION_SEED, SUITE_SEED = 10_000, 20_000, 1
# The held-out benchmark: BENCHMARK_SIZE arenas per level from its own suite seed.  generate_suite draws
# arena i of suite seed k from seed k * 100_003 + i: the benchmark's (k = 100..104) lie below 1.1e7, the
# training and validation suites' (k >= 10_000 for job seeds >= 0) above 1e9, the held-out suite's (k = 1, 2)
# below 3e5.
BENCHMARK_SEEDS = {level: 100 + i for i, level in enumerate(sorted(LEVELS))}
# Offsets of each level's training and validation pools from TRAINING_SEED / VALIDATION_SEED (plus the job's
# seed): sparse and dense as they always were, the other levels apart from both.
LEVEL_SEED_OFFSETS = {"sparse": 0, "dense": 500, "cluttered": 1000, "trap": 1500, "moving": 2000}
BENCHMARK_SIZE = 200


def job_arena(env) -> Arena:
    """The arena of the job's ``env`` config (one line naming the fault if it is bad)."""
    data = {k: v for k, v in asdict(env).items() if v is not None}
    try:
        return load_env(data, source_name=f"env {env.name!r}")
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


def generated(level: str, n: int, seed: int, max_time_s: float | None = None) -> list[Arena]:
    if n <= 0:
        return []
    suite = generate_suite(str(level), n, seed=seed)
    return suite if max_time_s is None else [replace(a, max_time_s=max_time_s) for a in suite]


def folder_suite(folder: str) -> list[Arena]:
    """Every arena file (``*.yaml``, ``*.yml``) in ``folder``, by file name: a suite of the user's own arenas."""
    path = Path(folder).expanduser()
    if not path.is_dir():
        raise ConfigError(f"suite.dir={folder}: no such folder")
    files = sorted(p for p in path.iterdir() if p.suffix in (".yaml", ".yml") and p.is_file())
    if not files:
        raise ConfigError(f"suite.dir={folder}: no arena files (*.yaml) in it")
    arenas = []
    for file in files:
        try:
            arenas.append(load_env(file))
        except ArenaError as error:
            raise ConfigError(str(error)) from None
    return arenas


def suite_arenas(level: str, n: int) -> list[Arena]:
    """The held-out suite of ``task=suite``: its own seeds for ``sparse`` and ``dense`` (as the results in the
    docs were measured), the held-out benchmark's first ``n`` arenas for the other levels."""
    if str(level) in ("sparse", "dense"):
        return generated(level, n, SUITE_SEED + (0 if str(level) == "sparse" else 1))
    return benchmark(level, n)


def benchmark(level: str, n: int = BENCHMARK_SIZE) -> list[Arena]:
    """The first ``n`` arenas of the held-out benchmark's ``level``."""
    if not 0 < n <= BENCHMARK_SIZE:
        raise ValueError(f"the benchmark has 1..{BENCHMARK_SIZE} arenas per level, got {n}")
    return list(_benchmark_arenas(str(level), n))


@functools.cache
def _benchmark_arenas(level: str, n: int) -> tuple[Arena, ...]:
    # Generating a level's 200 arenas takes about 25 s (the planner proves each solvable); a sweep's worker
    # process runs many jobs on the same levels, so it keeps them (arenas are frozen: nothing can change them).
    return tuple(generated(level, n, BENCHMARK_SEEDS[level]))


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
