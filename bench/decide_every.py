"""The fusion navigator deciding every step and every K steps (``controller.decide_every``): its outcomes on the
held-out benchmark and its speed, this machine.

    python bench/decide_every.py [K ...]      (default: 1 3)

For each K, the shipped tuned values (``presets/fusion_wdo.yaml``) on every level's 200 held-out arenas
(kinematic, ``groups`` sensing, two threads): success, collisions and SPL, each success's 95 % Wilson interval;
then the robot-steps/s of the closed loop on 100 ``dense`` and ``moving`` arenas (``sim_bench``'s way: medians
of 7), one and two threads.
"""

from __future__ import annotations

import sys

import numpy as np
from sim_bench import drop_stale_caches, fusion_steps_per_second  # bench/ is the script's folder

from pipeline.controllers import SHIPPED_DIR, FusionController
from sim import LEVELS, benchmark_arenas, rollout
from sim.benchmark import wilson
from sim.policies import FusionPolicy


def outcomes(theta, decide_every: int) -> None:
    print(f"\ndecide_every={decide_every}: the shipped values, 200 held-out arenas a level")
    print(f"{'level':>10s} {'success %':>10s} {'95 % interval':>15s} {'collided %':>11s} {'SPL':>6s}")
    for level in LEVELS:
        arenas = benchmark_arenas(level)
        table = rollout(FusionPolicy(theta, decide_every=decide_every), arenas, np.arange(len(arenas)), threads=2)
        low, high = wilson(int(table.reached.sum()), len(table))
        print(
            f"{level:>10s} {100 * table.reached.mean():10.1f} {100 * low:7.1f}–{100 * high:5.1f}"
            f" {100 * table.collided.mean():11.1f} {table.spl.mean():6.3f}"
        )


def main(every: list[int]) -> None:
    drop_stale_caches()
    theta = FusionController.theta_from_file(SHIPPED_DIR / "fusion_wdo.yaml")
    for decide_every in every:
        outcomes(theta, decide_every)
    print("\nrobot-steps/s, hand-set values, 100 arenas (median of 7)")
    print(f"{'level':>8s} {'decides':>8s} {'1 thread':>10s} {'2 threads':>10s}")
    for level in ("dense", "moving"):
        for decide_every in every:
            one, two = (fusion_steps_per_second(level, t, decide_every=decide_every) for t in (1, 2))
            print(f"{level:>8s} {'every ' + str(decide_every):>8s} {one:10,.0f} {two:10,.0f}")


if __name__ == "__main__":
    main([int(k) for k in sys.argv[1:]] or [1, 3])
