"""The oracle on every level: the held-out arenas it solves, its outcomes, and how fast it plans.

    python bench/oracle.py              # check every held-out arena (once; then cached), then measure
    python bench/oracle.py --physics 20 # also the first 20 of each level under PyBullet khepera_real

Prints, per level:

- the check (``sim.held_out``) of the benchmark's 200 held-out arenas, and of ``task=suite``'s own first 200 of
  ``sparse`` and ``dense`` (suite seeds 1 and 2): the raw solve rate (the share of first draws the oracle
  solves), the share redrawn, and the draws it rejected with their causes (the trained levels' in full);
  the wall time of the whole check on both cores;
- the oracle on the accepted arenas, kinematic: success, collisions and SPL;
- the median plan time (``sim.oracle.plan_route`` from the start, compiled, one core) over the first 20 arenas;
- with ``--physics N``: the same outcomes under PyBullet ``khepera_real`` on the first N of each level.
"""

from __future__ import annotations

import argparse
import statistics
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from sim import LEVELS, run_episode
from sim.benchmark import benchmark_arenas
from sim.held_out import cache_dir, solved_suite
from sim.levels import BENCHMARK_SIZE
from sim.oracle import OraclePolicy, plan_route

SUITES = [(name, level.held_out_seed) for name, level in LEVELS.items()] + [
    (name, level.suite_seed) for name, level in LEVELS.items() if level.suite_seed is not None
]


def checked(job):
    level, seed = job
    return level, seed, solved_suite(level, BENCHMARK_SIZE, seed)


def outcomes(arenas, backend: str) -> dict:
    """The oracle's success, collision rate and mean SPL over ``arenas`` (each its own seed, arena i: i)."""
    profile = "khepera_real" if backend == "pybullet" else "ideal"
    rows = [
        run_episode(OraclePolicy(a), a, backend=backend, profile=profile, seed=i).metrics for i, a in enumerate(arenas)
    ]
    return {key: float(np.mean([r[key] for r in rows])) for key in ("reached", "collided", "spl")}


def level_outcomes(job):
    level, backend, n = job
    return level, backend, outcomes(benchmark_arenas(level, n), backend)


def plan_times(level: str, n: int = 20) -> float:
    """The median plan time (s) from the start over the level's first ``n`` held-out arenas."""
    arenas = benchmark_arenas(level, n)
    plan_route(arenas[0])  # compiled, and its raster made, before the clock
    times = []
    for arena in arenas:
        started = time.perf_counter()
        plan_route(arena)
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--physics", type=int, default=0, help="arenas per level under PyBullet khepera_real")
    args = parser.parse_args()
    print(f"cache: {cache_dir()}")
    started = time.perf_counter()
    with ProcessPoolExecutor(2) as pool:
        suites = {(level, seed): got for level, seed, got in pool.map(checked, sorted(SUITES, key=_slowest_first))}
    wall = time.perf_counter() - started
    print(f"checked {len(suites) * BENCHMARK_SIZE} held-out arenas in {wall:.0f} s on 2 processes\n")
    print("| level | suite seed | raw solve rate | redrawn | draws rejected |")
    print("|---|---|---|---|---|")
    for (level, seed), got in suites.items():
        first = sum(c.draws == 1 for c in got) / len(got)
        rejected = sum(c.draws - 1 for c in got)
        print(f"| {level} | {seed} | {first:.1%} | {1 - first:.1%} | {rejected} |")
    for (level, seed), got in suites.items():
        for c in got:
            for cause in c.causes if LEVELS[level].trained else c.causes[:3]:
                print(f"  {level} (seed {seed}) rejected {cause}")
    jobs = [(level, "kinematic", BENCHMARK_SIZE) for level in LEVELS]
    jobs += [(level, "pybullet", args.physics) for level in LEVELS if args.physics]
    with ProcessPoolExecutor(2) as pool:
        results = list(pool.map(level_outcomes, jobs))
    print("\n| level | backend | arenas | success | collisions | SPL |")
    print("|---|---|---|---|---|---|")
    for (level, backend, n), (_, _, got) in zip(jobs, results):
        print(f"| {level} | {backend} | {n} | {got['reached']:.1%} | {got['collided']:.1%} | {got['spl']:.3f} |")
    print("\n| level | median plan time (s), first 20 arenas |")
    print("|---|---|")
    for level in LEVELS:
        print(f"| {level} | {plan_times(level):.3f} |")


def _slowest_first(suite) -> int:
    return 0 if suite[0] in ("narrow", "crowd") else 1


if __name__ == "__main__":
    main()
