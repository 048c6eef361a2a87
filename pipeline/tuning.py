"""Tuning the T1-SFLS: the training task, the tuners (WDO, pymoo's PSO / GA / DE / CMA-ES), seeds, the cache key.

Every tuner gets the same budget, ``pop_size * (max_iter + 1)`` evaluations
per seed, and a population seeded with the untuned controller (DESIGN
section 2: from random parcels alone WDO never beat it).  With several seeds
the winner is the one with the lowest cost on a separate validation pool when
there is one (the lowest training cost was not the best held out), else the
lowest training cost; every seed's numbers are kept for the spread.
"""

from __future__ import annotations

import hashlib
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fuzzy import PAPER_INITIAL
from wdo import minimize as wdo_minimize

from . import arenas as arena_pool
from .errors import ConfigError
from .fitness import CrmseFitness, RolloutFitness, Task

TUNERS = ("wdo", "pso", "ga", "de", "cmaes")
FITNESSES = ("rollout", "crmse")
CODE_PACKAGES = ("fuzzy", "wdo", "sim")


@dataclass
class TuneResult:
    theta: np.ndarray  # (30,) the winner
    seed: int
    history: list  # the winner's best training cost per iteration
    per_seed: list = field(default_factory=list)  # dicts: seed, train_cost, validation_cost, nfev
    evaluations: int = 0


def code_version() -> str:
    """A hash of the source of fuzzy, wdo and sim: tuned parameters are reused only for the same code."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for package in CODE_PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            digest.update(path.relative_to(root).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def training_task(training: dict, seed: int) -> Task:
    """Named arenas plus generated sparse/dense ones, each from ``starts_per_arena`` jittered starts."""
    arenas = [arena_pool.named_arena(n) for n in training["arenas"]]
    arenas = [_with_time(a, training["max_time_s"]) for a in arenas]
    arenas += arena_pool.generated("sparse", training["sparse"], arena_pool.TRAINING_SEED + seed, training["max_time_s"])
    arenas += arena_pool.generated("dense", training["dense"], arena_pool.TRAINING_SEED + 500 + seed,
                                   training["max_time_s"])
    return _task(arenas, training["starts_per_arena"], training["jitter_cm"], training["jitter_deg"], seed)


def validation_task(training: dict, seed: int) -> Task | None:
    arenas = arena_pool.generated("sparse", training["validation_sparse"], arena_pool.VALIDATION_SEED + seed,
                                  training["max_time_s"])
    arenas += arena_pool.generated("dense", training["validation_dense"], arena_pool.VALIDATION_SEED + 500 + seed,
                                   training["max_time_s"])
    return _task(arenas, 1, 0.0, 0.0, seed) if arenas else None


def _with_time(arena, max_time_s):
    from dataclasses import replace

    return replace(arena, max_time_s=min(arena.max_time_s, max_time_s))


def _task(arenas, starts_per_arena, jitter_cm, jitter_deg, seed) -> Task:
    if not arenas:
        raise ConfigError("optimiser.training has no arenas: name some or generate some")
    rng = np.random.default_rng(seed)
    arena_of, starts = [], []
    for i, arena in enumerate(arenas):
        for start in arena_pool.jittered_starts(arena, starts_per_arena, jitter_cm, jitter_deg, rng):
            arena_of.append(i)
            starts.append(start)
    return Task(list(arenas), np.array(arena_of, dtype=np.int64), np.array(starts, dtype=np.float64))


def tune_key(optimiser: dict, controller: dict, sensors: str, seed: int, task: Task) -> str:
    """The cache key of a tuning: optimiser settings, fitness, training arenas, seed, code version."""
    described = {
        "optimiser": optimiser, "sensors": sensors, "seed": seed,
        "navigator": {k: controller[k] for k in ("gain_per_rad", "defuzz", "and_op")},
        "training": [arena_pool.arena_description(a) for a in task.arenas],
        "starts": np.round(task.starts, 9).tolist(), "code": code_version(),
    }
    return hashlib.sha256(json.dumps(described, sort_keys=True, default=str).encode()).hexdigest()[:24]


def _progress(total: int, label: str):
    """A tqdm bar on a terminal; nothing in CI logs and pipes."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=label, unit="it", leave=False)


def _run_wdo(fun, optimiser: dict, seed: int, x0: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    bar = _progress(optimiser["max_iter"] + 1, f"WDO seed {seed}")
    history = []

    def callback(state):
        history.append(float(state.best_fun))
        if bar is not None:
            bar.update(1)
            bar.set_postfix(best=f"{state.best_fun:.3f}")

    result = wdo_minimize(fun, lower, upper, pop_size=optimiser["pop_size"], max_iter=optimiser["max_iter"],
                          RT=optimiser["RT"], g=optimiser["g"], alpha=optimiser["alpha"], c=optimiser["c"],
                          u_max=optimiser["u_max"], seed=seed, x0=x0, callback=callback)
    if bar is not None:
        bar.close()
    return result.x, float(result.fun), history or [float(result.fun)], int(result.nfev)


def _run_pymoo(fun, optimiser: dict, seed: int, x0: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    class Tuning(Problem):
        def __init__(self):
            super().__init__(n_var=lower.size, n_obj=1, xl=lower, xu=upper)

        def _evaluate(self, x, out, *args, **kwargs):
            out["F"] = np.asarray(fun(x)).reshape(-1, 1)

    pop = optimiser["pop_size"]
    rng = np.random.default_rng(seed)
    initial = np.vstack([x0, rng.uniform(lower, upper, (pop - 1, lower.size))])
    name = optimiser["name"]
    if name == "pso":
        from pymoo.algorithms.soo.nonconvex.pso import PSO

        algorithm = PSO(pop_size=pop, sampling=initial)
    elif name == "ga":
        from pymoo.algorithms.soo.nonconvex.ga import GA

        algorithm = GA(pop_size=pop, sampling=initial, eliminate_duplicates=True)
    elif name == "de":
        from pymoo.algorithms.soo.nonconvex.de import DE

        algorithm = DE(pop_size=pop, sampling=initial)
    else:
        from pymoo.algorithms.soo.nonconvex.cmaes import CMAES

        algorithm = CMAES(x0=x0, popsize=pop, sigma=0.25, restarts=0)
    budget = pop * (optimiser["max_iter"] + 1)
    history = []
    bar = _progress(optimiser["max_iter"] + 1, f"{name.upper()} seed {seed}")

    def callback(algo):
        history.append(float(algo.opt.get("F").min()))
        if bar is not None:
            bar.update(1)

    result = minimize(Tuning(), algorithm, ("n_eval", budget), seed=seed, callback=callback, verbose=False)
    if bar is not None:
        bar.close()
    return np.asarray(result.X, dtype=np.float64).reshape(-1), float(np.min(result.F)), history, int(
        result.algorithm.evaluator.n_eval)


def fitness_for(optimiser: dict, controller: dict, sensors: str, task: Task, seed: int):
    navigator_kw = {"gain_per_rad": controller["gain_per_rad"], "defuzz": controller["defuzz"],
                    "and_op": controller["and_op"]}
    if optimiser["fitness"] == "rollout":
        return RolloutFitness(task, sensors=sensors, failure_penalty=optimiser["failure_penalty"],
                              navigator_kw=navigator_kw, seed=seed)
    return CrmseFitness(task, sensors=sensors, navigator_kw=navigator_kw, dagger_rounds=optimiser["dagger_rounds"],
                        seed=seed)


VARIABLES = ("input", "input", "input", "output", "output")


def bounds(optimiser: dict) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper (30,) vectors in the 30-vector layout from ``optimiser.bounds``."""
    lower, upper = np.empty(30), np.empty(30)
    for v, kind in enumerate(VARIABLES):
        for term in range(2):
            for k, name in enumerate("abc"):
                lo, hi = optimiser["bounds"][f"{kind}_{name}"]
                lower[6 * v + 3 * term + k], upper[6 * v + 3 * term + k] = lo, hi
    return lower, upper


def tune(optimiser: dict, controller: dict, sensors: str, task: Task, validation: Task | None,
         base_seed: int = 0) -> TuneResult:
    """Tune with every seed ``base_seed + s`` for s in ``optimiser.seeds``; pick the winner (see the module docstring)."""
    lower, upper = bounds(optimiser)
    x0 = np.clip(PAPER_INITIAL, lower, upper)
    runner = _run_wdo if optimiser["name"] == "wdo" else _run_pymoo
    runs = []
    for seed in (base_seed + s for s in optimiser["seeds"]):
        fun = fitness_for(optimiser, controller, sensors, task, seed)
        x, cost, history, nfev = runner(fun, optimiser, seed, x0, lower, upper)
        for _ in range(optimiser["dagger_rounds"] if optimiser["fitness"] == "crmse" else 0):
            fun.aggregate(x)  # label the states this candidate visits, then fit again from it
            x, cost, more, n = runner(fun, optimiser, seed, x, lower, upper)
            history += more
            nfev += n
        entry = {"seed": seed, "train_cost": cost, "nfev": nfev}
        if validation is not None:
            check = RolloutFitness(validation, sensors=sensors, failure_penalty=optimiser["failure_penalty"],
                                   navigator_kw=fun.navigator_kw, seed=seed)
            entry["validation_cost"] = float(check(x)[0])
            entry["validation_success"] = check.success(x)
        runs.append((entry, x, history))
    pick = "validation_cost" if validation is not None else "train_cost"
    best = min(range(len(runs)), key=lambda i: runs[i][0][pick])
    entry, x, history = runs[best]
    return TuneResult(theta=x, seed=entry["seed"], history=history, per_seed=[r[0] for r in runs],
                      evaluations=sum(r[0]["nfev"] for r in runs))
