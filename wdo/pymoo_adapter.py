"""WDO as a pymoo algorithm, to run beside pymoo's PSO, GA, DE and CMA-ES.

    from pymoo.optimize import minimize
    from wdo.pymoo_adapter import WDO
    res = minimize(problem, WDO(pop_size=20), ("n_eval", 10_000), seed=1)

Single-objective, box-bounded, unconstrained problems.  pymoo's generator
(``algorithm.random_state``, seeded by ``minimize(..., seed=...)``) drives the
same :class:`wdo.WindDrivenOptimizer`, so a pymoo run equals ``wdo.minimize``
with the same generator.
"""

from __future__ import annotations

import numpy as np
from pymoo.core.algorithm import Algorithm
from pymoo.core.population import Population
from pymoo.termination.default import DefaultSingleObjectiveTermination
from pymoo.util.display.single import SingleObjectiveOutput

from .optimizer import WDOSettings, WindDrivenOptimizer


class WDO(Algorithm):
    """Wind Driven Optimization for ``pymoo.optimize.minimize``.

    Parameters
    ----------
    pop_size, RT, g, alpha, c, u_max, x0 : as in :func:`wdo.minimize`.
    """

    def __init__(
        self,
        pop_size=WDOSettings.pop_size,
        RT=WDOSettings.RT,
        g=WDOSettings.g,
        alpha=WDOSettings.alpha,
        c=WDOSettings.c,
        u_max=WDOSettings.u_max,
        x0=None,
        output=None,
        **kwargs,
    ):
        super().__init__(output=output or SingleObjectiveOutput(), **kwargs)
        if self.termination is None:
            self.termination = DefaultSingleObjectiveTermination()
        self.coefficients = dict(pop_size=pop_size, RT=RT, g=g, alpha=alpha, c=c, u_max=u_max)
        self.x0 = x0
        self.optimizer: WindDrivenOptimizer | None = None

    def _setup(self, problem, **kwargs):
        if problem.n_obj != 1 or problem.n_ieq_constr or problem.n_eq_constr:
            raise ValueError("WDO handles single-objective problems without constraints")
        self.optimizer = WindDrivenOptimizer(
            problem.xl, problem.xu, seed=self.random_state, x0=self.x0, **self.coefficients
        )

    def _initialize_infill(self):
        return Population.new("X", self.optimizer.ask())

    def _initialize_advance(self, infills=None, **kwargs):
        self._told(infills)

    def _infill(self):
        return Population.new("X", self.optimizer.ask())

    def _advance(self, infills=None, **kwargs):
        self._told(infills)

    def _told(self, infills):
        self.optimizer.tell(infills.get("F")[:, 0])
        self.pop = infills

    def _set_optimum(self):
        opt = self.optimizer
        self.opt = Population.new("X", opt.best_x[None, :], "F", np.array([[opt.best_fun]]))
