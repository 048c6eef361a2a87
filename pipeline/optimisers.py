"""The ``optimiser`` group: each tuner as a pymoo algorithm, all run by ``pymoo.optimize.minimize``.

The budget (population, iterations, seeds) is the ``tuning`` group's and the
same for every tuner; a tuner only makes its algorithm.  Every population
holds the untuned controller: WDO places it as its first parcel, the others
get it as the first row of their initial sampling (uniform otherwise).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from omegaconf import MISSING

from wdo import WDOSettings

from .errors import positive

LABELS = {"wdo": "WDO", "pso": "PSO", "ga": "GA", "de": "DE", "cmaes": "CMA-ES"}


@dataclass
class Optimiser:
    """What every tuner has: a ``name`` for tags and tables."""

    name: str = MISSING

    @property
    def label(self) -> str:
        """The tuner as tables and controller labels name it (``Fuzzy-PSO``)."""
        return LABELS.get(self.name, self.name.upper())

    def algorithm(self, pop_size: int, x0: np.ndarray, lower: np.ndarray, upper: np.ndarray, rng: np.random.Generator):
        """A pymoo algorithm with ``pop_size`` candidates per iteration that starts from ``x0`` (D,)."""
        raise NotImplementedError

    @staticmethod
    def sampling(pop_size, x0, lower, upper, rng) -> np.ndarray:
        """(pop_size, D): ``x0`` and uniform draws inside the bounds."""
        return np.vstack([x0, rng.uniform(lower, upper, (pop_size - 1, lower.size))])


@dataclass
class WDO(Optimiser):
    """Wind Driven Optimization (``wdo``), coefficients defaulting to the reference's."""

    RT: float = WDOSettings.RT
    g: float = WDOSettings.g
    alpha: float = WDOSettings.alpha
    c: float = WDOSettings.c
    u_max: float = WDOSettings.u_max

    def __post_init__(self):
        for key in ("RT", "u_max"):
            positive(f"optimiser.{key}", getattr(self, key))
        for key in ("g", "alpha", "c"):
            positive(f"optimiser.{key}", getattr(self, key), zero_ok=True)

    def algorithm(self, pop_size, x0, lower, upper, rng):
        from wdo.pymoo_adapter import WDO as PymooWDO

        return PymooWDO(pop_size=pop_size, x0=x0, RT=self.RT, g=self.g, alpha=self.alpha, c=self.c, u_max=self.u_max)


@dataclass
class PSO(Optimiser):
    def algorithm(self, pop_size, x0, lower, upper, rng):
        from pymoo.algorithms.soo.nonconvex.pso import PSO as Algorithm

        return Algorithm(pop_size=pop_size, sampling=self.sampling(pop_size, x0, lower, upper, rng))


@dataclass
class GA(Optimiser):
    def algorithm(self, pop_size, x0, lower, upper, rng):
        from pymoo.algorithms.soo.nonconvex.ga import GA as Algorithm

        return Algorithm(
            pop_size=pop_size, sampling=self.sampling(pop_size, x0, lower, upper, rng), eliminate_duplicates=True
        )


@dataclass
class DE(Optimiser):
    def algorithm(self, pop_size, x0, lower, upper, rng):
        from pymoo.algorithms.soo.nonconvex.de import DE as Algorithm

        return Algorithm(pop_size=pop_size, sampling=self.sampling(pop_size, x0, lower, upper, rng))


CMA_SEED_FOR_0 = 2**31 - 1


@dataclass
class CMAES(Optimiser):
    sigma: float = 0.25  # initial step, as a share of the bounds' width

    def __post_init__(self):
        positive("optimiser.sigma", self.sigma)

    def algorithm(self, pop_size, x0, lower, upper, rng):
        from pymoo.algorithms.soo.nonconvex.cmaes import CMAES as Algorithm

        class Seeded(Algorithm):
            """pymoo hands the run's seed to the ``cma`` library, which reads a seed of 0 as "seed from the
            clock": seed 0 gets a fixed stand-in instead, so that every seed reproduces (others unchanged)."""

            def _setup(self, problem, **kwargs):
                super()._setup(problem, **kwargs)
                if not self.options["seed"]:
                    self.options["seed"] = CMA_SEED_FOR_0

        return Seeded(x0=x0, popsize=pop_size, sigma=self.sigma, restarts=0)
