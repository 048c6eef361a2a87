"""Any pymoo algorithm (WDO's adapter, PSO, CMA-ES, ...), or any library's loop that calls a fitness itself
(pygmo's, NiaPy's), run to an exact budget, its evaluations logged.

Tuners compared at equal budgets must spend exactly the same number of evaluations: pymoo's ``n_eval``
termination stops after the generation that crosses it, so :func:`run_budgeted` answers the candidates asked
for past the budget with +inf, unevaluated (CMA-ES evaluates its start point first, so its last generation
overshoots).  :class:`EvaluationLog` is a checkpoint without pickling the algorithm: a run is deterministic
given its seed, so a resumed run replays it, answering each batch already in the log from the log (after
checking that it asks for the same candidates) and evaluating only the rest; it ends bit-identical to a run
never stopped.  :func:`run_driven` does the same for a loop that owns the iteration: its fitness calls go
through a :class:`Ledger`, which stops the loop (:class:`BudgetSpent`) at the budget.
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


class BudgetSpent(Exception):
    """Raised into a library's loop by :meth:`Ledger.evaluate` once the budget is spent."""


class Ledger:
    """The fitness a library's loop calls: exactly ``budget`` evaluations of ``fun`` through ``log``, the best
    candidate so far, and its cost after every ``pop_size`` evaluations (one tuner iteration's worth, so that
    every tuner's history has a point per population it could have evaluated)."""

    def __init__(self, fun, budget: int, pop_size: int, log: EvaluationLog, save_every: int, on_iteration):
        self.fun, self.budget, self.pop_size, self.log = fun, int(budget), int(pop_size), log
        self.save_every, self.on_iteration = save_every, on_iteration
        self.spent, self.best_x, self.best, self.history = 0, None, np.inf, []
        self.failure: BaseException | None = None  # what the fitness raised, which a library may wrap

    @property
    def exhausted(self) -> bool:
        return self.spent >= self.budget

    def evaluate(self, x) -> np.ndarray:
        """Costs (N,) of candidates (N, D): those past the budget answered +inf, then :class:`BudgetSpent`."""
        x = np.atleast_2d(np.asarray(x, dtype=np.float64))
        if self.exhausted:
            raise BudgetSpent
        k = min(len(x), self.budget - self.spent)
        costs = np.full(len(x), np.inf)
        try:
            costs[:k] = self.log.evaluate(self.fun, x[:k])
        except BaseException as error:
            self.failure = error
            raise
        self.spent += k
        if np.min(costs[:k]) < self.best:
            i = int(np.argmin(costs[:k]))
            self.best, self.best_x = float(costs[i]), x[i].copy()
        while self.spent >= self.pop_size * (len(self.history) + 1):
            self.history.append(self.best)
            if self.on_iteration is not None:
                self.on_iteration(self.best)
            if len(self.history) % self.save_every == 0:
                self.log.save()
        return costs


def run_driven(
    fun: Callable[[np.ndarray], np.ndarray],
    drive: Callable,
    budget: int,
    pop_size: int,
    *,
    log: EvaluationLog | None = None,
    save_every: int = 5,
    on_iteration: Callable[[float], None] | None = None,
):
    """Minimise ``fun`` (candidates (N, D) -> costs (N,)) with a loop of its own, spending exactly ``budget``
    evaluations: ``drive(evaluate, remaining, best_x)`` runs it with ``evaluate`` as its fitness
    (:meth:`Ledger.evaluate`) and is called again, from the best so far, until the budget is spent.  Returns
    what :func:`run_budgeted` does."""
    ledger = Ledger(fun, budget, pop_size, EvaluationLog() if log is None else log, save_every, on_iteration)
    while not ledger.exhausted:
        before = ledger.spent
        try:
            drive(ledger.evaluate, ledger.budget - ledger.spent, ledger.best_x)
        except BaseException:  # BudgetSpent, the fitness's error, or a library's own wrapping either
            if ledger.failure is not None:
                raise ledger.failure from None
            if not ledger.exhausted:
                raise
        if ledger.spent == before:
            raise RuntimeError("the tuner's loop ended without evaluating anything")
    ledger.log.save()
    return ledger.best_x, ledger.best, ledger.history, ledger.spent
