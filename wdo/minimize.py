"""``minimize``: a thin loop over :class:`WindDrivenOptimizer`."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .optimizer import WDOSettings, WindDrivenOptimizer, load_state, save_state


@dataclass(frozen=True)
class IterationState:
    """What ``callback`` sees after every evaluated population.

    ``iteration`` 0 is the initial population; ``pressures`` (P,) are sorted
    ascending (non-finite as inf); ``best_x`` is in real units.
    """

    iteration: int
    best_x: np.ndarray
    best_fun: float
    pressures: np.ndarray
    nfev: int


@dataclass
class OptimizeResult:
    """Outcome of :func:`minimize`.

    Attributes
    ----------
    x : (D,) best candidate, real units.   fun : its pressure.
    nfev : evaluations.   nit : update iterations done (0 = initial population only).
    history : (nit + 1,) best pressure after each evaluated population.
    population : list of (positions (P, D) real, pressures (P,)) per iteration,
        when ``keep_population=True``.
    n_nonfinite : non-finite pressures seen.   elapsed_s : wall time of this call.
    message : why it stopped.   success : True unless every pressure was non-finite.
    """

    x: np.ndarray
    fun: float
    nfev: int
    nit: int
    history: np.ndarray
    n_nonfinite: int
    elapsed_s: float
    message: str
    success: bool
    population: list = field(default_factory=list)


def minimize(
    fun: Callable[[np.ndarray], np.ndarray],
    lower,
    upper,
    *,
    pop_size: int = WDOSettings.pop_size,
    max_iter: int = 100,
    RT: float = WDOSettings.RT,
    g: float = WDOSettings.g,
    alpha: float = WDOSettings.alpha,
    c: float = WDOSettings.c,
    u_max: float = WDOSettings.u_max,
    seed=None,
    x0=None,
    callback: Callable[[IterationState], bool | None] | None = None,
    checkpoint: str | os.PathLike | None = None,
    checkpoint_every: int = 10,
    resume_from: str | os.PathLike | None = None,
    keep_population: bool = False,
) -> OptimizeResult:
    """Minimize ``fun`` over the box [lower, upper] with Wind Driven Optimization.

    Parameters
    ----------
    fun : callable
        Maps a (P, D) array of candidates in real units to (P,) pressures; one
        call per iteration.
    lower, upper : array_like (D,)
    pop_size, RT, g, alpha, c, u_max
        Population and update coefficients (reference defaults; u_max 0.3 as the paper).
    max_iter : int
        Update iterations after the initial population (the reference's
        ``maxit = 500`` is ``max_iter = 499``).
    seed : int, numpy.random.Generator or None
    x0 : array_like (k, D), optional
        Candidates placed in the initial population (e.g. an untuned controller).
    callback : callable, optional
        ``callback(IterationState)`` after every population; returning True stops.
    checkpoint : path, optional
        Write the whole state there (atomically, .npz) every ``checkpoint_every``
        iterations and at the end.
    resume_from : path, optional
        Continue a checkpointed run; the result is bit-identical to an
        uninterrupted one.  The settings must be the same.
    keep_population : bool
        Keep every population and its pressures in ``result.population``.
    """
    if int(max_iter) != max_iter or max_iter < 1:
        raise ValueError(f"max_iter must be an integer >= 1, got {max_iter!r}")
    if int(checkpoint_every) != checkpoint_every or checkpoint_every < 1:
        raise ValueError(f"checkpoint_every must be an integer >= 1, got {checkpoint_every!r}")
    start = time.perf_counter()
    coefficients = dict(pop_size=pop_size, RT=RT, g=g, alpha=alpha, c=c, u_max=u_max)
    if resume_from is not None:
        opt, history = _resumed(resume_from, lower, upper, coefficients)
    else:
        opt = WindDrivenOptimizer(lower, upper, **coefficients, seed=seed, x0=x0)
        history = []
    population, message = _iterate(opt, fun, history, max_iter, callback, checkpoint, checkpoint_every, keep_population)
    return OptimizeResult(
        x=opt.best_x,
        fun=opt.best_fun,
        nfev=opt.nfev,
        nit=opt.iteration,
        history=np.asarray(history),
        n_nonfinite=opt.n_nonfinite,
        elapsed_s=time.perf_counter() - start,
        message=message,
        success=bool(np.isfinite(opt.best_fun)),
        population=population,
    )


def _resumed(path, lower, upper, coefficients: dict) -> tuple[WindDrivenOptimizer, list]:
    """The optimizer and best-pressure history of the checkpoint at ``path``; ValueError when its bounds or
    coefficients are not the ones given."""
    state = load_state(path)
    opt = WindDrivenOptimizer.from_state(state)
    given = WindDrivenOptimizer(lower, upper, **coefficients, seed=0)  # validates the arguments
    same_bounds = np.array_equal(given.lower, opt.lower) and np.array_equal(given.upper, opt.upper)
    if given.settings != opt.settings or not same_bounds:
        raise ValueError(f"resume_from={path}: its bounds or coefficients differ from the ones given")
    return opt, list(state["history"])


def _iterate(opt, fun, history: list, max_iter: int, callback, checkpoint, checkpoint_every: int, keep_population):
    """Ask, evaluate and tell until ``max_iter`` or the callback stops it, checkpointing on the way; appends
    each iteration's best pressure to ``history``.  Returns (the populations kept, why it stopped)."""
    population = []
    while opt.iteration < max_iter:
        x = opt.ask()
        pressures = np.asarray(fun(x), dtype=np.float64)
        opt.tell(pressures)
        history.append(opt.best_fun)
        if keep_population:
            population.append((opt.to_real(opt.positions), opt.pressures.copy()))
        if checkpoint is not None and (opt.iteration % checkpoint_every == 0 or opt.iteration == max_iter):
            save_state(checkpoint, opt.state(), history=np.asarray(history))
        if callback is not None:
            info = IterationState(opt.iteration, opt.best_x, opt.best_fun, opt.pressures.copy(), opt.nfev)
            if callback(info) is True:
                if checkpoint is not None:
                    save_state(checkpoint, opt.state(), history=np.asarray(history))
                return population, f"callback asked to stop at iteration {opt.iteration}"
    return population, f"max_iter={max_iter} reached"
