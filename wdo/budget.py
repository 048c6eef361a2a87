"""Any pymoo algorithm (WDO's adapter, PSO, CMA-ES, ...) run to an exact budget, its evaluations logged.

Tuners compared at equal budgets must spend exactly the same number of evaluations: pymoo's ``n_eval``
termination stops after the generation that crosses it, so :func:`run_budgeted` answers the candidates asked
for past the budget with +inf, unevaluated (CMA-ES evaluates its start point first, so its last generation
overshoots).  :class:`EvaluationLog` is a checkpoint without pickling the algorithm: a run is deterministic
given its seed, so a resumed run replays it, answering each batch already in the log from the log (after
checking that it asks for the same candidates) and evaluating only the rest; it ends bit-identical to a run
never stopped.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable

import numpy as np


class EvaluationLog:
    """Every batch a run evaluated, in order, saved to ``path`` (.npz; None: kept in memory) on :meth:`save`."""

    def __init__(self, path: Path | None = None):
        self.path, self.xs, self.costs, self.replayed = path, [], [], 0
        if path is not None and path.exists():
            with np.load(path) as saved:
                sizes = np.cumsum(saved["sizes"])[:-1]
                self.xs = np.split(saved["x"], sizes)
                self.costs = np.split(saved["cost"], sizes)
        self.saved = len(self.xs)

    def evaluate(self, fun, x: np.ndarray) -> np.ndarray:
        """``fun(x)`` (costs (N,) of candidates (N, D)), or the logged costs of this batch when replaying."""
        if self.replayed < len(self.xs):
            if not np.array_equal(self.xs[self.replayed], x):
                raise RuntimeError(f"{self.path}: the tuning asks for other candidates than it did; remove it")
            self.replayed += 1
            return self.costs[self.replayed - 1]
        costs = np.asarray(fun(x), dtype=np.float64)
        self.xs.append(np.array(x, dtype=np.float64))
        self.costs.append(costs)
        self.replayed += 1
        return costs

    def save(self) -> None:
        """Write the log if it holds batches not yet written."""
        if self.path is None or len(self.xs) == self.saved:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        part = self.path.with_name(self.path.name + ".part.npz")
        sizes = [len(c) for c in self.costs]
        np.savez(part, x=np.concatenate(self.xs), cost=np.concatenate(self.costs), sizes=sizes)
        os.replace(part, self.path)  # a kill leaves the old checkpoint or the new one, never half of one
        self.saved = len(self.xs)


def run_budgeted(
    fun: Callable[[np.ndarray], np.ndarray],
    algorithm,
    budget: int,
    lower: np.ndarray,
    upper: np.ndarray,
    seed: int,
    *,
    log: EvaluationLog | None = None,
    save_every: int = 5,
    on_iteration: Callable[[float], None] | None = None,
):
    """Minimise ``fun`` (candidates (N, D) -> costs (N,)) over the box ``lower``..``upper`` (D,) with the pymoo
    ``algorithm``, spending exactly ``budget`` evaluations.

    ``log`` is saved every ``save_every`` iterations and at the end; ``on_iteration(best cost so far)`` runs
    after each.  Returns (best x (D,), its cost, the best cost per iteration, evaluations spent).
    """
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    log = EvaluationLog() if log is None else log

    class Budgeted(Problem):
        def __init__(self):
            super().__init__(n_var=lower.size, n_obj=1, xl=lower, xu=upper)
            self.spent = 0

        def _evaluate(self, x, out, *args, **kwargs):
            k = min(len(x), budget - self.spent)
            costs = np.full(len(x), np.inf)
            costs[:k] = log.evaluate(fun, x[:k]) if k > 0 else []
            self.spent += k
            out["F"] = costs.reshape(-1, 1)

    history = []

    def callback(running):
        history.append(float(running.opt.get("F").min()))
        if on_iteration is not None:
            on_iteration(history[-1])
        if len(history) % save_every == 0:
            log.save()

    problem = Budgeted()
    result = minimize(problem, algorithm, ("n_eval", budget), seed=seed, callback=callback, verbose=False)
    log.save()
    return np.asarray(result.X, dtype=np.float64).reshape(-1), float(np.min(result.F)), history, problem.spent
