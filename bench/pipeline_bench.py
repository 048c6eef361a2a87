"""What the pipeline's jobs cost beside their simulation, this machine, medians.

    python bench/pipeline_bench.py

- **Tuning**: the quick start's tuning (``tuning=quick``: WDO, 10 x 9 candidates, one
  seed, its training and validation arenas, compiled rollouts on every core) with
  exact cones, beside the ray fan, in the same run.
- **A job's fixed cost**: a kinematic ``run`` job in this process (``t1sfls`` on
  ``walls``, one episode, no GIF) against its episode alone; the difference is the job's own
  cost (config, MLflow run, params, metrics, artifacts), with its figures off and on.
- **Compiling**: ``python -m pipeline task=tune env=walls controller=fwdo
  sim=kinematic`` in a fresh process with an empty numba cache and again with the
  cache it wrote; the difference is the compile time a fresh machine pays once.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra

ROOT = Path(__file__).parents[1]


def config(*overrides):
    from pipeline.config import load
    from pipeline.schemas import register

    register()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3", job_name="pipeline"):
        return load(compose("config", overrides=list(overrides)))


def tuning_seconds(sensing: str, repeats: int = 3) -> float:
    from pipeline import tuning

    conf = config(f"sensing={sensing}")
    task = tuning.training_task(conf.tuning.training, conf.seed)
    validation = tuning.validation_task(conf.tuning.training, conf.seed)

    def once():
        tuning.tune(conf.tuning, conf.optimiser, conf.controller, conf.sensor_model(), task, validation)

    once()  # compiled and warm
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        once()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def job_fixed_cost(figures: bool, repeats: int = 5) -> tuple[float, float]:
    """(whole job, its episode alone) seconds."""
    from pipeline import jobs
    from pipeline.arenas import job_arena
    from sim import run_episode

    with tempfile.TemporaryDirectory() as folder:
        overrides = ["controller=t1sfls", "sim=kinematic", f"figures={str(figures).lower()}", "animation=false"]
        conf = config(*overrides, f"tracking.uri=sqlite:///{folder}/mlflow.db")
        jobs.run_job(conf)  # the store created, everything imported and compiled
        whole, alone = [], []
        arena = job_arena(conf.env)
        for _ in range(repeats):
            start = time.perf_counter()
            jobs.run_job(conf)
            whole.append(time.perf_counter() - start)
            start = time.perf_counter()
            run_episode(conf.controller.policy(arena, conf.controller.preset()), arena, sensors=conf.sensor_model())
            alone.append(time.perf_counter() - start)
    return float(np.median(whole)), float(np.median(alone))


def quick_tune_wall(cache: str, store: str) -> float:
    command = [sys.executable, "-m", "pipeline", "task=tune", "env=walls", "controller=fwdo", "sim=kinematic"]
    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    start = time.perf_counter()
    subprocess.run(command + [f"tracking.uri=sqlite:///{store}"], cwd=ROOT, env=env, check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    print("quick-start tuning (tuning=quick, WDO, 90 candidates; median of 3), seconds")
    cones, rays = tuning_seconds("cones"), tuning_seconds("rays")
    print(f"  exact cones {cones:6.2f}    ray fan {rays:6.2f}    ratio {rays / cones:4.1f}x")
    print("\na kinematic run job (t1sfls on walls, one episode; median of 5), seconds")
    for figures in (False, True):
        whole, alone = job_fixed_cost(figures)
        label = "on " if figures else "off"
        print(f"  figures {label}: job {whole:5.2f}, its episode {alone:5.3f}, fixed {whole - alone:5.2f}")
    print("\ncompiling: task=tune env=walls controller=fwdo sim=kinematic in a fresh process, seconds")
    with tempfile.TemporaryDirectory() as folder:
        cold = quick_tune_wall(f"{folder}/numba", f"{folder}/a.db")
        warm = quick_tune_wall(f"{folder}/numba", f"{folder}/b.db")
    print(f"  empty numba cache {cold:5.1f}, warm cache {warm:5.1f}: compiling costs {cold - warm:4.1f}")


if __name__ == "__main__":
    main()
