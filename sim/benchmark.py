"""The held-out benchmark: its arenas per level, a policy driven over a suite, and the outcome statistics.

The levels and their seeds are ``sim.levels.LEVELS``.  ``benchmark_arenas(level, n)`` is the first ``n`` of a
level's ``BENCHMARK_SIZE`` held-out arenas, each one the oracle solves (``sim.held_out``); ``pool(level, n,
seed)`` a tuning pool (unchecked); ``drive_suite`` one kinematic episode per arena; ``suite_outcomes`` its
rates with 95 % Wilson intervals.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd

from .arena import Arena
from .episode import run_episode
from .generate import generate_suite
from .held_out import solved_suite
from .levels import BENCHMARK_SIZE, LEVELS
from .levels import level as level_named
from .rollout import rollout

OUTCOMES = ("reached", "collided", "timeout", "trapped", "too_slow", "gave_up")


def generated(level: str, n: int, seed: int, max_time_s: float | None = None) -> list[Arena]:
    """``n`` arenas of ``level`` from suite seed ``seed``, each with ``max_time_s`` when given."""
    if n <= 0:
        return []
    suite = generate_suite(str(level), n, seed=seed)
    return suite if max_time_s is None else [replace(a, max_time_s=max_time_s) for a in suite]


def pool(level: str, n: int, base_seed: int, job_seed: int, max_time_s: float | None = None) -> list[Arena]:
    """A tuning pool of ``level``: ``n`` arenas from ``base_seed`` (``TRAINING_SEED`` or ``VALIDATION_SEED``)
    plus the level's pool offset plus the job's seed."""
    return generated(level, n, base_seed + level_named(level).pool_offset + job_seed, max_time_s)


def pools(counts: dict, base_seed: int, job_seed: int, max_time_s: float | None = None) -> tuple[list, list]:
    """Every level's tuning pool of ``counts[level]`` arenas (:func:`pool`, the levels in ``LEVELS`` order):
    (the arenas, each one's level name)."""
    arenas, levels = [], []
    for level in LEVELS:
        arenas += pool(level, counts[level], base_seed, job_seed, max_time_s)
        levels += [level] * counts[level]
    return arenas, levels


def benchmark_arenas(level: str, n: int = BENCHMARK_SIZE, on_check=None) -> list[Arena]:
    """The first ``n`` arenas of the held-out benchmark's ``level``, each one the oracle solves
    (``sim.held_out``).  ``on_check(i)``: called after each arena checked now (not found in the cache)."""
    level_named(level)
    if not 0 < n <= BENCHMARK_SIZE:
        raise ValueError(f"the benchmark has 1..{BENCHMARK_SIZE} arenas per level, got {n}")
    return _held_out_arenas(str(level), n, level_named(level).held_out_seed, on_check)


_HELD_OUT: dict = {}  # (level, n, suite seed) -> arenas: a sweep's worker runs many jobs on the same levels


def _held_out_arenas(level: str, n: int, seed: int, on_check) -> list[Arena]:
    if (level, n, seed) not in _HELD_OUT:  # arenas are frozen: nothing can change them
        _HELD_OUT[level, n, seed] = tuple(c.arena for c in solved_suite(level, n, seed, on_check))
    return list(_HELD_OUT[level, n, seed])


def suite_arenas(level: str, n: int, on_check=None) -> list[Arena]:
    """``task=suite``'s held-out suite of ``level``: from the level's own suite seed where it has one
    (``sparse`` and ``dense``, as the results in the docs were measured), else the benchmark's first ``n``;
    each one the oracle solves."""
    seed = level_named(level).suite_seed
    return benchmark_arenas(level, n, on_check) if seed is None else _held_out_arenas(str(level), n, seed, on_check)


def drive_suite(
    make_policy,
    arenas,
    *,
    per_arena: bool,
    dt_s: float,
    sensors,
    seed: int,
    threads=None,
    backend: str = "kinematic",
    profile="ideal",
    physics=None,
    on_episode=None,
):
    """One episode per arena from its start, as a table (one row per arena).

    Parameters
    ----------
    make_policy : callable(arena or None) -> policy
    per_arena : bool
        The policy needs its arena (a map): episodes one by one; else, kinematic, one batched rollout.
    dt_s : float, s
    backend, profile, physics : as ``run_episode``'s; another backend than kinematic drives one by one.
    on_episode : callable(row dict), optional
        Called with each arena's row as it ends (batched: all of them at the end), for progress.
    """
    on_episode = on_episode or (lambda row: None)
    if per_arena or backend != "kinematic":
        episode = dict(backend=backend, seed=seed, dt_s=dt_s, sensors=sensors, profile=profile, physics=physics)
        rows = []
        for i, a in enumerate(arenas):
            rows.append(dict(arena=a.name, robot=i, **run_episode(make_policy(a), a, **episode).metrics))
            on_episode(rows[-1])
        return pd.DataFrame(rows)
    robots = np.arange(len(arenas))
    policy = make_policy(None)
    table = rollout(policy, arenas, robots, dt_s=dt_s, sensors=sensors, seed=seed, threads=threads, profile=profile)
    for row in table.to_dict("records"):
        on_episode(row)
    return table


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a rate of ``successes`` in ``n``."""
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def suite_outcomes(table: pd.DataFrame) -> dict:
    """A suite's statistics (``table``: :func:`drive_suite`'s): each outcome's rate with its Wilson interval
    (``reached_rate``, ``_lo``, ``_hi``), the mean SPL and, over the arenas reached, the median path / optimal,
    time (s) and smoothness (rad of turning)."""
    n = len(table)
    summary = {"arenas": float(n)}
    for key in OUTCOMES:
        k = int(table[key].sum())
        lo, hi = wilson(k, n)
        summary.update({f"{key}_rate": k / n, f"{key}_rate_lo": lo, f"{key}_rate_hi": hi})
    reached = table[table["reached"] == 1]
    medians = (
        ("median_path_ratio", "path_ratio"),
        ("median_time_s", "time_s"),
        ("median_smoothness_rad", "smoothness"),
    )
    for key, column in medians:
        summary[key] = float(reached[column].median()) if len(reached) else math.nan
    summary["spl"] = float(table["spl"].mean())
    return summary


def physics_check(make_policy, arenas, *, dt_s: float, sensors, seed: int) -> tuple[pd.DataFrame, dict]:
    """One episode per arena under PyBullet with the ``khepera_real`` profile (arena i's noise from
    ``seed + i``), the policy ``make_policy(arena)``: (one row per arena, ``physics_<outcome>_rate`` for
    reached, collided, timeout and gave_up, ``physics_spl``, ``physics_arenas``)."""
    rows = []
    for i, arena in enumerate(arenas):
        episode = run_episode(
            make_policy(arena),
            arena,
            backend="pybullet",
            profile="khepera_real",
            seed=seed + i,
            dt_s=dt_s,
            sensors=sensors,
        )
        rows.append(dict(arena=arena.name, **episode.metrics))
    table = pd.DataFrame(rows)
    summary = {"physics_arenas": float(len(table))}
    for key in ("reached", "collided", "timeout", "gave_up"):
        summary[f"physics_{key}_rate"] = float(table[key].mean())
    summary["physics_spl"] = float(table["spl"].mean())
    return table, summary
