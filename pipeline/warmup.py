"""Compile the numba kernels of a job in a helper process, while the job starts.

On a fresh clone numba's on-disk cache is empty, and compiling the kernels of
one fuzzy job takes about 14 s of one core: longer than the job spends starting
(Hydra, MLflow's import, opening the store).  With two cores a helper process
(``python -m pipeline.warmup PART ...``) compiles them into numba's cache
meanwhile, by running the same calls in a tiny arena, and prints ``ready PART``
as each part is done; the job waits for the parts it needs before its first
kernel call and then loads them from the cache.  Only parts not yet cached go
to the helper.  The helper is only a speed-up: if it fails, the
job compiles what it needs itself.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

PARTS = ("weighted_average", "rollout", "pybullet", "centroid")
# What `controller=fwdo` on pybullet calls, in the order the job needs them.  (Two helpers side by
# side measured no faster here: with the job itself, three processes share two cores.)
QUICK_START = ("weighted_average", "rollout", "pybullet")

# Hydra's flags that print and exit without running a job: no helper for them
_NO_JOB_FLAGS = {"--help", "-h", "--hydra-help", "--cfg", "-c", "--info", "-i", "--shell-completion", "-sc",
                 "--version"}


def wanted(argv) -> bool:
    """Whether a command line will run a job that calls kernels (not ``--help``, ``--cfg``, ``task=report``)."""
    return not any(a.split("=")[0] in _NO_JOB_FLAGS or a == "task=report" for a in argv)


def parts_for(cfg: dict, *, tuning: bool = False) -> list[str]:
    """The parts (see ``PARTS``) a resolved job config calls to tune (``tuning``) or for its episodes or suite."""
    from .controllers import FUZZY

    task, c = cfg["task"], cfg["controller"]
    if tuning:
        return [c["defuzz"], "rollout"]
    if task == "tune":
        return []
    parts = [c["defuzz"]] if c["name"] in FUZZY else []
    if task == "suite" or cfg["sim"]["backend"] == "kinematic":
        parts.append("rollout")
    elif task == "run":
        parts.append("pybullet")
    return parts


class Helper:
    """A helper process compiling ``parts`` in order; ``wait(parts)`` returns once those are compiled.

    A helper that ends (or fails) early counts as done: the job compiles whatever is missing itself.
    """

    def __init__(self, parts):
        root = str(Path(__file__).resolve().parent.parent)  # where this pipeline package imports from
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")]))}
        self.parts = tuple(parts)
        self.process = subprocess.Popen([sys.executable, "-m", "pipeline.warmup", *self.parts], env=env, text=True,
                                        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        self.ready: set[str] = set()

    def wait(self, parts) -> None:
        """Block until every one of ``parts`` is compiled (parts this helper does not compile are not waited for)."""
        while not self.ready.issuperset(p for p in parts if p in self.parts):
            line = self.process.stdout.readline()
            if not line:
                self.ready.update(self.parts)
            elif line.startswith("ready "):
                self.ready.add(line.split()[1])

    def __reduce__(self):
        # a launcher that pickles the job function (joblib) gets no helper: its processes compile for themselves
        return _no_helper, ()

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.kill()  # numba writes each cache file whole: nothing is left half-written
        self.process.wait()
        self.process.stdout.close()


def _no_helper() -> None:
    return None


@contextlib.contextmanager
def helper(argv, parts=QUICK_START):
    """A ``Helper`` for the ``parts`` not yet cached, or None (all cached, or ``argv`` runs no job).

    Stopped on leaving.  Checking the cache imports the kernels' modules, which the job needs anyway.
    """
    cold = [p for p in parts if not cached(p)] if wanted(argv) else []
    running = Helper(cold) if cold else None
    try:
        yield running
    finally:
        if running is not None:
            running.stop()


def _dispatchers(part: str) -> list:
    """The numba dispatchers that ``part`` compiles (entry points; they compile what they call)."""
    from fuzzy import _kernels as fk
    from sim import kinematic, raycast, sensors

    return {"weighted_average": [fk.infer_weighted_average, fk.clipped_columns],
            "centroid": [fk.infer_centroid, fk.clipped_columns],
            "rollout": [kinematic.sense_all, kinematic.advance],
            "pybullet": [sensors.sense_from_rays, raycast.clearance]}[part]


def cached(part: str) -> bool:
    """Every kernel of ``part`` is in numba's cache and current with its source."""
    try:  # numba's own staleness test (the source stamp in the index); private API, hence the guard
        return all(bool(d._cache._cache_file._load_index()) for d in _dispatchers(part))
    except Exception:  # noqa: BLE001 - an unknown layout means "not known to be cached"
        return False


def compile_part(part: str) -> None:
    """Call the kernels of ``part`` once (only those: a fixed policy drives), in a small arena for 0.3 s."""
    from fuzzy import PAPER_INITIAL, Navigator
    from sim import Arena, Box, Circle, MovingCircle, rollout, run_episode, sensor_model

    if part in ("weighted_average", "centroid"):  # a population of two, as the rollout fitness runs it
        obs = {"d_f": np.full(2, 50.0), "d_l": np.full(2, 30.0), "d_r": np.full(2, 90.0),
               "goal_bearing_rad": np.zeros(2), "goal_distance_cm": np.full(2, 80.0)}
        Navigator(np.stack([PAPER_INITIAL] * 2), defuzz=part)(obs)
        return
    arena = Arena("warm-up", 120.0, 100.0, start=(20.0, 50.0, 0.0), goal=(100.0, 50.0, 6.0),
                  circles=(Circle(60.0, 20.0, 8.0),), boxes=(Box(60.0, 80.0, 20.0, 4.0),),
                  moving=(MovingCircle(6.0, ((90.0, 10.0), (90.0, 90.0)), 5.0, "pingpong"),), max_time_s=0.3)
    model = sensor_model("groups", noise_sd_cm=1.0)

    def policy(obs):
        return np.full(len(obs["d_f"]), 12.0), np.full(len(obs["d_f"]), 10.0)

    if part == "rollout":
        rollout(policy, [arena], [0, 0], sensors=model)
    elif part == "pybullet":
        run_episode(policy, arena, backend="pybullet", sensors=model)


def main(parts) -> None:
    unknown = set(parts) - set(PARTS)
    if unknown:
        sys.exit(f"error: unknown warm-up parts {sorted(unknown)}; known: {', '.join(PARTS)}")
    for part in parts:
        compile_part(part)  # a cached kernel is only loaded
        print("ready", part, flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
