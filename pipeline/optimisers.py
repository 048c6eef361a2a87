"""The ``optimiser`` group: WDO and pymoo's tuners as pymoo algorithms, run by ``pymoo.optimize.minimize``;
and any single-objective algorithm of pygmo (``optimiser=pygmo``) or NiaPy (``optimiser=niapy``), which run
their own loops (``wdo.budget.run_driven``).

The budget (population, iterations, seeds) is the ``tuning`` group's and the
same for every tuner, to the evaluation; a tuner only makes its algorithm.
Every population holds the untuned controller: WDO places it as its first
parcel, the others get it as the first row of their initial sampling (uniform
otherwise).
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from typing import Any, Dict

import numpy as np
from omegaconf import MISSING

from wdo import WDOSettings
from wdo.budget import run_budgeted, run_driven

from .errors import ConfigError, positive

LABELS = {"wdo": "WDO", "pso": "PSO", "ga": "GA", "de": "DE", "cmaes": "CMA-ES"}
LABELS |= {"gaco": "ACO", "simulated_annealing": "SA", "gwo": "GWO", "bee_colony": "ABC", "ihs": "HS", "sade": "SaDE"}
LABELS |= {"CuckooSearch": "CS", "GreyWolfOptimizer": "GWO", "ArtificialBeeColonyAlgorithm": "ABC"}
LABELS |= {"HarmonySearch": "HS", "SimulatedAnnealing": "SA", "FireflyAlgorithm": "FA", "BatAlgorithm": "BA"}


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

    def run_settings(self, evaluations: int, pop_size: int, dim: int) -> dict:
        """The settings a library's algorithm runs with beyond the config's (its run length's defaults)."""
        return {}

    def run(self, fun, budget: int, pop_size: int, x0, lower, upper, seed: int, **budgeted):
        """Minimise ``fun`` (candidates (N, D) -> costs (N,)) in ``lower``..``upper`` from ``x0`` with exactly
        ``budget`` evaluations (``wdo.budget.run_budgeted``'s result; ``budgeted``: its log and callbacks)."""
        algorithm = self.algorithm(pop_size, x0, lower, upper, np.random.default_rng(seed))
        return run_budgeted(fun, algorithm, budget, lower, upper, seed, **budgeted)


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


def _unknown(library: str, name: str, known) -> ConfigError:
    close = difflib.get_close_matches(name, known, n=4, cutoff=0.4)
    hint = f"close: {', '.join(close)}" if close else f"it has {', '.join(sorted(known))}"
    return ConfigError(f"optimiser.name={name!r}: {library} has no such single-objective algorithm ({hint})")


#: pygmo's algorithms for one objective in a box; its others are multi-objective, constrained or local
PYGMO_ALGORITHMS = (
    "bee_colony", "cmaes", "compass_search", "de", "de1220", "gaco", "gwo", "ihs", "pso", "pso_gen", "sade",
    "sea", "sga", "simulated_annealing", "xnes",
)  # fmt: skip


def _pygmo_defaults(name: str, evaluations: int, pop_size: int, dim: int) -> dict:
    """The run length that spends about ``evaluations`` after the first population (each algorithm's own
    schedule, such as GWO's or ACO's, runs to its end then), and gaco's kernel no larger than the population."""
    if name == "compass_search":
        return {"max_fevals": evaluations}
    if name == "simulated_annealing":  # n_T_adj x n_range_adj x bin_size x dim evaluations: cool to the end
        temperatures = max(1, min(10, evaluations // dim))
        return {"n_T_adj": temperatures, "n_range_adj": 1, "bin_size": max(1, evaluations // (dim * temperatures))}
    per_generation = {"bee_colony": 2 * pop_size, "ihs": 1, "sea": 1}.get(name, pop_size)
    defaults = {"gen": max(1, evaluations // per_generation)}
    return defaults | ({"ker": min(63, pop_size)} if name == "gaco" else {})


class _PygmoProblem:
    """A pygmo problem (UDP) of the ledger's fitness; pygmo deep-copies a UDP, which would copy the ledger, so a
    copy is the problem itself (one thread evaluates)."""

    def __init__(self, evaluate, lower, upper):
        self.evaluate, self.bounds = evaluate, (np.asarray(lower), np.asarray(upper))

    def fitness(self, x):
        return [float(self.evaluate(x)[0])]

    def batch_fitness(self, dvs):
        return self.evaluate(np.reshape(dvs, (-1, self.bounds[0].size)))

    def get_bounds(self):
        return self.bounds

    def __deepcopy__(self, memo):
        return self


@dataclass
class Pygmo(Optimiser):
    """One of pygmo's single-objective algorithms (``name``: :data:`PYGMO_ALGORITHMS`), made with ``settings``
    over its run length's defaults; it evaluates in batches (pygmo's ``bfe``) where it can (gaco, pso_gen,
    cmaes), one candidate at a time otherwise.  Its first population is the lab's sampling, evaluated at once."""

    name: str = "gaco"
    settings: Dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if self.name not in PYGMO_ALGORITHMS:
            raise _unknown("pygmo", self.name, PYGMO_ALGORITHMS)
        self._algorithm(100, 10, 2, 0)  # bad settings fail now

    def run_settings(self, evaluations, pop_size, dim):
        return _pygmo_defaults(self.name, evaluations - pop_size, pop_size, dim) | dict(self.settings)

    def _algorithm(self, evaluations: int, pop_size: int, dim: int, seed: int):
        import pygmo

        kwargs = _pygmo_defaults(self.name, evaluations, pop_size, dim) | dict(self.settings)
        if self.name != "compass_search":  # deterministic
            kwargs["seed"] = seed
        try:
            algorithm = getattr(pygmo, self.name)(**kwargs)
        except TypeError as error:  # pybind11 lists the signature: name its arguments
            takes = sorted(set(re.findall(r"(\w+): (?:typing|bool)", str(error))) - {"seed"})
            raise ConfigError(
                f"optimiser=pygmo name={self.name}: bad settings {dict(self.settings)}; it takes {takes}"
            ) from None
        except ValueError as error:
            raise ConfigError(f"optimiser=pygmo name={self.name}: {str(error).splitlines()[0]}") from None
        if hasattr(algorithm, "set_bfe"):
            algorithm.set_bfe(pygmo.bfe(pygmo.member_bfe()))
        return pygmo.algorithm(algorithm)

    def run(self, fun, budget, pop_size, x0, lower, upper, seed, **budgeted):
        import pygmo

        rng = np.random.default_rng(seed)

        def drive(evaluate, remaining, best_x):
            problem = pygmo.problem(_PygmoProblem(evaluate, lower, upper))
            start = self.sampling(pop_size, x0 if best_x is None else best_x, lower, upper, rng)
            population = pygmo.population(problem, size=0, seed=int(rng.integers(2**31)))
            for x, cost in zip(start, evaluate(start)):
                population.push_back(x, [cost])
            algorithm = self._algorithm(remaining - pop_size, pop_size, lower.size, int(rng.integers(2**31)))
            try:
                algorithm.evolve(population)
            except ValueError as error:  # pygmo's own checks, such as a population too small for it
                what = [line for line in str(error).splitlines() if line.startswith("what:")] or [str(error)]
                where = f"optimiser=pygmo name={self.name}, tuning.pop_size={pop_size}"
                raise ConfigError(f"{where}: {what[0].removeprefix('what:').strip()}") from None

        return run_driven(fun, drive, budget, pop_size, **budgeted)


def _niapy_algorithms() -> tuple[str, ...]:
    from niapy.util.factory import _algorithm_options

    return tuple(_algorithm_options())


@dataclass
class NiaPy(Optimiser):
    """One of NiaPy's algorithms (``name``, as NiaPy lists them), made with ``settings``; it evaluates one
    candidate at a time.  Its first population's first member is the untuned controller (for the algorithms
    whose members are NiaPy Individual objects, such as its bee colony, moved there after the draw: an
    evaluation of the budget spent on the member it replaces)."""

    name: str = "CuckooSearch"
    settings: Dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if self.name not in _niapy_algorithms():
            raise _unknown("NiaPy", self.name, _niapy_algorithms())
        self._algorithm(10, 0)  # bad settings fail now

    def run_settings(self, evaluations, pop_size, dim):
        kept = (bool, int, float, str)
        return {k: v for k, v in self._algorithm(pop_size, 0).get_parameters().items() if isinstance(v, kept)}

    def _algorithm(self, pop_size: int, seed: int):
        from niapy.util.factory import get_algorithm

        try:
            algorithm = get_algorithm(self.name, population_size=pop_size, seed=seed, **self.settings)
        except (TypeError, ValueError) as error:
            raise ConfigError(f"optimiser=niapy name={self.name}: {str(error).splitlines()[0]}") from None
        unknown = set(self.settings) - set(algorithm.get_parameters())  # NiaPy ignores what it does not know
        if unknown:
            takes = sorted(
                set(algorithm.get_parameters()) - {"population_size", "individual_type", "initialization_function"}
            )
            raise ConfigError(f"optimiser=niapy name={self.name}: no setting {sorted(unknown)}; it takes {takes}")
        return algorithm

    def run(self, fun, budget, pop_size, x0, lower, upper, seed, **budgeted):
        from niapy.problems import Problem
        from niapy.task import Task

        rng = np.random.default_rng(seed)

        def drive(evaluate, remaining, best_x):
            class Fitness(Problem):
                def _evaluate(self, x):
                    return float(evaluate(x)[0])

            algorithm = self._algorithm(pop_size, int(rng.integers(2**31)))
            algorithm.initialization_function = _starting_from(
                algorithm.initialization_function, x0 if best_x is None else best_x
            )
            algorithm.run(Task(problem=Fitness(lower.size, lower, upper), max_evals=remaining))

        return run_driven(fun, drive, budget, pop_size, **budgeted)


def _starting_from(initialise, x0):
    """NiaPy's ``initialization_function`` with the first member of the population it draws at ``x0``: drawn
    there for arrays (NiaPy's default), moved there after the draw for its Individual objects."""
    from niapy.algorithms.algorithm import default_numpy_init

    def start(task, population_size, rng, **kwargs):
        if initialise is default_numpy_init:
            population = rng.uniform(task.lower, task.upper, (population_size, task.dimension))
            population[0] = x0
            return population, np.apply_along_axis(task.eval, 1, population)
        population, costs = initialise(task=task, population_size=population_size, rng=rng, **kwargs)
        if isinstance(population, np.ndarray) and population.dtype != object:
            population[0] = x0
            costs[0] = task.eval(population[0])
        else:  # NiaPy Individual objects
            population[0].x = np.array(x0, dtype=np.float64)
            population[0].evaluate(task, rng=rng)
            costs[0] = population[0].f
        return population, costs

    return start
