"""KheperaNav-v0's throughput with random actions through the Python API: the native vector env beside
Gymnasium's SyncVectorEnv over the single env, in the same run.  env-steps/s, median of repeats.

    python bench/gym_bench.py [--robots 400] [--threads 2] [--repeats 7]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

ID = "sim.gym:KheperaNav-v0"


def rate(envs, n_robots: int, steps: int, repeats: int) -> float:
    """Median env-steps/s of ``steps`` vector steps with actions sampled from the action space."""
    envs.reset(seed=0)
    envs.action_space.seed(0)
    for _ in range(20):  # warm: compiled kernels loaded, threads started
        envs.step(envs.action_space.sample())
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            envs.step(envs.action_space.sample())
        rates.append(n_robots * steps / (time.perf_counter() - start))
    envs.close()
    return float(np.median(rates))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=400)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--arena", default="walls")
    args = parser.parse_args()
    n = args.robots
    native = {
        threads: rate(
            gym.make_vec(ID, num_envs=n, vectorization_mode="vector_entry_point", arena=args.arena, threads=threads),
            n,
            200,
            args.repeats,
        )
        for threads in sorted({1, args.threads})
    }
    sync = rate(gym.make_vec(ID, num_envs=n, vectorization_mode="sync", arena=args.arena), n, 10, args.repeats)
    print(f"KheperaNav-v0 in {args.arena}, {n} robots, random actions, env-steps/s (median of {args.repeats})")
    print(f"{'vectorization':<34}{'env-steps/s':>14}{'x sync':>9}")
    for threads, value in native.items():
        print(f"{f'native vector env, {threads} thread(s)':<34}{value:>14,.0f}{value / sync:>9.1f}")
    print(f"{'SyncVectorEnv over the single env':<34}{sync:>14,.0f}{1.0:>9.1f}")


if __name__ == "__main__":
    main()
