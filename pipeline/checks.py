"""Checks across fields, run before anything else: each failure is one line naming the setting."""

from __future__ import annotations

import math

from fuzzy.engine import AND_OPS, DEFUZZ_MODES

from .errors import ConfigError
from .tuning import FITNESSES, TUNERS

TASKS = ("run", "tune", "suite", "report")
CONTROLLERS = ("t1sfls", "fwdo", "fwdo_paper", "faisal2013", "cherroun2013", "expert")
SENSORS = ("groups", "narrow", "paper_literal")
BACKENDS = ("kinematic", "pybullet")
PROFILES = ("ideal", "khepera_real")


def _choice(name, value, allowed):
    if value not in allowed:
        raise ConfigError(f"{name} must be one of {', '.join(allowed)}, got {value!r}")


def _positive(name, value, *, zero_ok=False):
    ok = isinstance(value, (int, float)) and math.isfinite(value) and (value >= 0 if zero_ok else value > 0)
    if not ok:
        raise ConfigError(f"{name} must be {'>= 0' if zero_ok else '> 0'} and finite, got {value!r}")


def check_config(cfg: dict) -> None:
    """Raise ConfigError on the first bad setting of a resolved job config."""
    _choice("task", cfg["task"], TASKS)
    _choice("sensors", cfg["sensors"], SENSORS)
    c = cfg["controller"]
    _choice("controller.name", c["name"], CONTROLLERS)
    _choice("controller.defuzz", c["defuzz"], DEFUZZ_MODES)
    _choice("controller.and_op", c["and_op"], AND_OPS)
    _positive("controller.gain_per_rad", c["gain_per_rad"])
    s = cfg["sim"]
    _choice("sim.backend", s["backend"], BACKENDS)
    _choice("sim.profile", s["profile"], PROFILES)
    _positive("sim.dt_s", s["dt_s"])
    _positive("sim.physics_hz", s["physics_hz"])
    steps = s["physics_hz"] * s["dt_s"]
    if s["backend"] == "pybullet" and abs(steps - round(steps)) > 1e-6:
        raise ConfigError(f"sim.dt_s ({s['dt_s']}) must be a whole number of physics steps (1/{s['physics_hz']} s)")
    if s["solver_iterations"] < 1:
        raise ConfigError(f"sim.solver_iterations must be >= 1, got {s['solver_iterations']}")
    e = cfg["episodes"]
    if e["count"] < 1:
        raise ConfigError(f"episodes.count must be >= 1, got {e['count']}")
    for key in ("jitter_cm", "jitter_deg", "noise_sd_cm"):
        _positive(f"episodes.{key}", e[key], zero_ok=True)
    _choice("suite.level", cfg["suite"]["level"], ("sparse", "dense"))
    if cfg["suite"]["count"] < 1:
        raise ConfigError(f"suite.count must be >= 1, got {cfg['suite']['count']}")
    o = cfg["optimiser"]
    _choice("optimiser.name", o["name"], TUNERS)
    _choice("optimiser.fitness", o["fitness"], FITNESSES)
    if o["pop_size"] < 2:
        raise ConfigError(f"optimiser.pop_size must be >= 2, got {o['pop_size']}")
    if o["max_iter"] < 1:
        raise ConfigError(f"optimiser.max_iter must be >= 1, got {o['max_iter']}")
    if not o["seeds"]:
        raise ConfigError("optimiser.seeds must list at least one seed")
    if o["dagger_rounds"] < 0:
        raise ConfigError(f"optimiser.dagger_rounds must be >= 0, got {o['dagger_rounds']}")
    for key in ("failure_penalty", "RT", "u_max"):
        _positive(f"optimiser.{key}", o[key])
    for key in ("g", "alpha", "c"):
        _positive(f"optimiser.{key}", o[key], zero_ok=True)
    for key, pair in o["bounds"].items():
        if len(pair) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in pair):
            raise ConfigError(f"optimiser.bounds.{key} must be [low, high] of finite numbers, got {pair!r}")
        if not pair[0] < pair[1]:
            raise ConfigError(f"optimiser.bounds.{key}: low must be < high, got {pair!r}")
        if key.endswith(("_a", "_b")) and pair[0] <= 0:
            raise ConfigError(f"optimiser.bounds.{key}: a and b must stay > 0, got {pair!r}")
    t = o["training"]
    for key in ("sparse", "dense", "validation_sparse", "validation_dense"):
        if t[key] < 0:
            raise ConfigError(f"optimiser.training.{key} must be >= 0, got {t[key]}")
    if t["starts_per_arena"] < 1:
        raise ConfigError(f"optimiser.training.starts_per_arena must be >= 1, got {t['starts_per_arena']}")
    for key in ("jitter_cm", "jitter_deg"):
        _positive(f"optimiser.training.{key}", t[key], zero_ok=True)
    _positive("optimiser.training.max_time_s", t["max_time_s"])
