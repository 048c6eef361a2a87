"""Tuning a fuzzy controller: the training task, the cache key, and one run of every tuner through pymoo.

Every tuner (the ``optimiser`` group) runs in ``pymoo.optimize.minimize`` with
the same budget, ``pop_size * (max_iter + 1)`` evaluations per seed, and a
population that holds the untuned controller (from random parcels alone WDO
never beat it: docs/paper.md).  With several seeds the winner is the one with
the lowest cost on a separate validation pool when there is one (the lowest
training cost was not the best held out), else the lowest training cost;
every seed's numbers are kept for the spread.  On a validation pool the untuned
start competes too: a tuning no seed of which beats it there returns the start
(``kept_start``; a tuning that fits its training arenas can lose held out).  With
``tuning.every_level`` a seed must also be no worse than the start on any level's
part of the pool: the mean cost weighs a level's collisions far above another's
longer paths, and a winner by the mean alone traded paths on the static levels
for fewer collisions among moving obstacles.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from sim import LEVELS
from sim.benchmark import pools
from sim.fitness import CrmseFitness, RolloutFitness, Task
from sim.levels import TRAINING_SEED, VALIDATION_SEED
from wdo.budget import EvaluationLog

from . import arenas as arena_pool
from . import phases
from .config import Fitness, TrainingConf, TuningConf
from .errors import ConfigError
from .progress import bar

CODE_PACKAGES = ("fuzzy", "wdo", "sim")
CODE_FILES = ("pipeline/optimisers.py",)  # the tuners' own run settings (a library algorithm's schedule)


@dataclass
class TuneResult:
    theta: np.ndarray  # (30,) the winner
    seed: int
    history: list  # the winner's best training cost per iteration
    per_seed: list = field(default_factory=list)  # dicts: seed, train_cost, nfev, validation scores
    histories: list = field(default_factory=list)  # every seed's best training cost per iteration, in per_seed's order
    evaluations: int = 0
    start: dict | None = None  # the untuned start's validation scores (RolloutFitness.validate), with a validation pool
    kept_start: bool = False  # no seed beat the start on the validation pool: theta is the start


def code_version() -> str:
    """A hash of the source of fuzzy, wdo, sim and the tuners: tuned parameters are reused only for the same
    code."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    paths = [path for package in CODE_PACKAGES for path in sorted((root / package).rglob("*.py"))]
    for path in paths + [root / name for name in CODE_FILES]:
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


#: :func:`code_version` as this process imported the sources: a tuning's key names the code the job runs,
#: not files edited while it ran.
IMPORTED_CODE_VERSION = code_version()


def drop_stale_kernel_caches(root: Path | None = None, packages=CODE_PACKAGES) -> int:
    """Delete numba's cache files (``*.nbi``, ``*.nbc``) under ``packages`` when a source file there is newer
    than one of them; returns how many went.

    numba checks a cached kernel against its own file only: one compiled before an edit to a function it
    calls in another file would run the old callee under the new :func:`code_version`, and a tuning would
    store results of code its key does not name."""
    root = Path(__file__).resolve().parents[1] if root is None else root
    try:
        caches = [path for package in packages for path in (root / package).rglob("*.nb[ic]")]
        if not caches:
            return 0
        newest = max(path.stat().st_mtime for package in packages for path in (root / package).rglob("*.py"))
        if min(path.stat().st_mtime for path in caches) >= newest:
            return 0
    except FileNotFoundError:  # another job is deleting them
        return 0
    for path in caches:
        path.unlink(missing_ok=True)
    return len(caches)


def training_task(training: TrainingConf, seed: int, conf_dirs=(arena_pool.CONF_DIR,), *, dt_s: float = 0.1) -> Task:
    """Named arenas (level ``named``) plus generated ones of every level, each from ``starts_per_arena``
    jittered starts."""
    t = training
    arenas = [arena_pool.named_arena(n, conf_dirs) for n in t.arenas]
    arenas = [replace(a, max_time_s=min(a.max_time_s, t.max_time_s)) for a in arenas]
    generated, levels = pools({level: getattr(t, level) for level in LEVELS}, TRAINING_SEED, seed, t.max_time_s)
    arenas, levels = arenas + generated, ["named"] * len(arenas) + levels
    if not arenas:
        raise ConfigError("tuning.training has no arenas: name some or generate some")
    return Task.jittered(arenas, t.starts_per_arena, t.jitter_cm, t.jitter_deg, seed, levels, dt_s)


def arena_task(arena, training: TrainingConf, seed: int, *, dt_s: float = 0.1) -> Task:
    """The paper's protocol: the one arena a job drives, from ``starts_per_arena`` jittered starts."""
    t = training
    arena = replace(arena, max_time_s=min(arena.max_time_s, t.max_time_s))
    return Task.jittered([arena], t.starts_per_arena, t.jitter_cm, t.jitter_deg, seed, dt_s=dt_s)


def validation_task(training: TrainingConf, seed: int, *, dt_s: float = 0.1) -> Task | None:
    """Generated arenas of every level (``training.validation_<level>`` of each), each from its own start;
    None when there are none."""
    counts = {level: getattr(training, f"validation_{level}") for level in LEVELS}
    arenas, levels = pools(counts, VALIDATION_SEED, seed, training.max_time_s)
    return Task.jittered(arenas, 1, 0.0, 0.0, seed, levels, dt_s) if arenas else None


def tune_key(tuning: TuningConf, optimiser, navigator: dict, sensors: str, seed: int, task: Task) -> str:
    """The cache key of a tuning: tuner and budget, fitness, controller settings (``navigator``), training arenas,
    seed, code version."""
    described = {
        "optimiser": {"class": type(optimiser).__qualname__, **asdict(optimiser)},
        # tuning.fusion is read only through FusionController.tuning_for, which copies it into the fields above;
        # how often a tuning checkpoints does not change what it finds
        "tuning": {k: v for k, v in asdict(tuning).items() if k not in ("fusion", "checkpoint_every")},
        "sensors": str(sensors),
        "seed": seed,
        "navigator": navigator,
        "training": [arena_pool.arena_description(a) for a in task.arenas],
        "starts": np.round(task.starts, 9).tolist(),
        "dt_s": task.dt_s,
        "code": IMPORTED_CODE_VERSION,
    }
    return hashlib.sha256(json.dumps(described, sort_keys=True, default=str).encode()).hexdigest()[:24]


def run_tuner(
    fun, optimiser, tuning: TuningConf, seed: int, x0, lower, upper, progress, checkpoint: Path | None = None
):
    """One seed of one tuner (``Optimiser.run``): (x (D,), cost, history of the best cost per
    iteration, evaluations), exactly ``tuning.evaluations_per_seed`` of them.  With ``checkpoint`` (a .npz
    path) its evaluations are saved there every ``tuning.checkpoint_every`` iterations and when it ends, and
    a run that finds the file resumes from it (a finished one replays without evaluating anything)."""

    populations = []

    def on_iteration(best: float) -> None:
        populations.append(best)
        if len(populations) > 1:  # the first population is the start, not an iteration
            progress.update(1)
        progress.set_postfix(best=f"{best:.3f}")

    return optimiser.run(
        fun,
        tuning.evaluations_per_seed,
        tuning.pop_size,
        x0,
        lower,
        upper,
        seed,
        log=EvaluationLog(checkpoint),
        save_every=tuning.checkpoint_every,
        on_iteration=on_iteration,
    )


def rollout_fitness(tuning: TuningConf, controller, sensors, task: Task, seed: int, threads=None, reference=None):
    return RolloutFitness(
        task,
        sensors=sensors,
        failure_penalty=tuning.failure_penalty,
        collision_penalty=tuning.collision_penalty,
        population=controller.population,
        seed=seed,
        threads=threads,
        reference=reference,
    )


def fitness_for(tuning: TuningConf, controller, sensors, task: Task, seed: int, threads=None, start=None):
    """The training fitness; with ``tuning.worst_level``, relative to ``start`` (D,) level by level."""
    if tuning.fitness == Fitness.rollout:
        reference = start if tuning.worst_level else None
        return rollout_fitness(tuning, controller, sensors, task, seed, threads, reference)
    if not hasattr(controller, "navigator_settings"):
        raise ConfigError(
            f"tuning.fitness=crmse fits the T1-SFLS's wheel speeds; controller {controller.name!r} "
            "tunes by rollout only"
        )
    return CrmseFitness(
        task,
        sensors=sensors,
        population=controller.population,
        dagger_rounds=tuning.dagger_rounds,
        seed=seed,
    )


def tune(
    tuning: TuningConf,
    optimiser,
    controller,
    sensors,
    task: Task,
    validation: Task | None,
    base_seed: int = 0,
    threads: int | None = None,
    checkpoints: Path | None = None,
) -> TuneResult:
    """Tune ``controller`` (``search_space``, ``population``: ``pipeline.controllers``) with every seed
    ``base_seed + s`` for s in ``tuning.seeds``; pick the winner (see the module docstring).

    With ``checkpoints`` (a folder), each seed's (and round's) tuning is checkpointed there, so that the
    same call after a kill resumes and ends bit-identical; the folder is removed at the end.
    """
    x0, lower, upper = controller.search_space(tuning)
    rounds = tuning.dagger_rounds if tuning.fitness == Fitness.crmse else 0
    restarts = len(tuning.seeds) * (rounds + 1)
    what = f"tuning ({optimiser.name}): {tuning.max_iter} iterations x {restarts} run{'s' * (restarts > 1)}"
    progress = bar(restarts * tuning.max_iter, what)
    # every candidate is validated on the same rollout seed (the same sensor noise, if any): comparable costs
    check = None if validation is None else rollout_fitness(tuning, controller, sensors, validation, base_seed, threads)
    runs = []
    for seed in (base_seed + s for s in tuning.seeds):
        phases.enter("tuning")
        fun = fitness_for(tuning, controller, sensors, task, seed, threads, x0)
        x, history, nfev = x0, [], 0
        for stage in range(rounds + 1):
            if stage:
                fun.aggregate(x)  # label the states this candidate visits, then fit again from it
            log = None if checkpoints is None else checkpoints / f"seed{seed}_round{stage}.npz"
            x, cost, more, n = run_tuner(fun, optimiser, tuning, seed, x, lower, upper, progress, log)
            history += more
            nfev += n
        entry = {"seed": seed, "train_cost": cost, "nfev": nfev}
        if check is not None:
            entry |= check.validate(x)
        runs.append((entry, x, history))
    progress.close()
    if checkpoints is not None:
        shutil.rmtree(checkpoints, ignore_errors=True)
    pick = "validation_cost" if validation is not None else "train_cost"
    start, kept_start, eligible = None, False, runs
    if check is not None:
        start = check.validate(x0)
        if tuning.every_level:  # a seed worse than the start on any level's validation pairs cannot win
            per_level = [k for k in start if k.startswith("validation_cost_")]
            eligible = [run for run in runs if all(run[0][k] <= start[k] for k in per_level)]
    entry, x, history = min(eligible or runs, key=lambda run: run[0][pick])
    if check is not None:
        kept_start = not eligible or start["validation_cost"] < entry["validation_cost"]
    return TuneResult(
        theta=np.asarray(x0, dtype=np.float64) if kept_start else x,
        seed=entry["seed"],
        history=history,
        per_seed=[r[0] for r in runs],
        histories=[r[2] for r in runs],
        evaluations=sum(r[0]["nfev"] for r in runs),
        start=start,
        kept_start=kept_start,
    )
