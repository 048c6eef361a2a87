"""Arenas for jobs: the job's own (from the env config group), named ones, generated pools, jittered starts."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from sim import KHEPERA3, Arena, ArenaError, generate_suite, load_env
from sim.geometry import point_clearance

from .errors import ConfigError

ENV_DIR = Path(__file__).resolve().parents[1] / "conf" / "env"

# Seeds of generated pools, kept apart so tuning, validation and the held-out suite never share an arena.
TRAINING_SEED, VALIDATION_SEED, SUITE_SEED = 10_000, 20_000, 1


def job_arena(env_cfg: dict) -> Arena:
    """The arena of the job's ``env`` config (one line naming the fault if it is bad)."""
    data = {k: v for k, v in env_cfg.items() if v is not None}
    try:
        return load_env(data, source_name=f"env {env_cfg.get('name')!r}")
    except ArenaError as error:
        raise ConfigError(str(error)) from None


def named_arena(name: str) -> Arena:
    """An arena file of conf/env by its name."""
    path = ENV_DIR / f"{name}.yaml"
    if not path.exists():
        known = ", ".join(sorted(p.stem for p in ENV_DIR.glob("*.yaml")))
        raise ConfigError(f"unknown arena {name!r} (conf/env has: {known})")
    try:
        return load_env(path)
    except ArenaError as error:
        raise ConfigError(str(error)) from None


def arena_description(arena: Arena) -> dict:
    """What identifies an arena's content, for cache keys."""
    return {"name": arena.name, "size": [arena.width, arena.height], "start": list(arena.start),
            "goal": list(arena.goal), "circles": arena.circle_array().round(6).tolist(),
            "boxes": arena.box_array().round(6).tolist(),
            "moving": [[m.r, list(map(list, m.waypoints)), m.speed, m.mode] for m in arena.moving]}


def generated(level: str, n: int, seed: int, max_time_s: float | None = None) -> list[Arena]:
    if n <= 0:
        return []
    suite = generate_suite(level, n, seed=seed)
    if max_time_s is not None:
        from dataclasses import replace

        suite = [replace(a, max_time_s=max_time_s) for a in suite]
    return suite


def jittered_starts(arena: Arena, count: int, jitter_cm: float, jitter_deg: float, rng: np.random.Generator):
    """``count`` starts (x, y, heading_rad) around the arena's, each clear of obstacles; the first is the arena's."""
    starts = [tuple(arena.start)]
    while len(starts) < count:
        for _ in range(100):
            x = arena.start[0] + rng.uniform(-jitter_cm, jitter_cm)
            y = arena.start[1] + rng.uniform(-jitter_cm, jitter_cm)
            heading = arena.start[2] + math.radians(rng.uniform(-jitter_deg, jitter_deg))
            inside = KHEPERA3.radius_cm < x < arena.width - KHEPERA3.radius_cm and \
                KHEPERA3.radius_cm < y < arena.height - KHEPERA3.radius_cm
            if inside and point_clearance(arena, x, y)[0] > KHEPERA3.radius_cm + 1.0:
                starts.append((x, y, heading))
                break
        else:
            starts.append(tuple(arena.start))
    return starts
