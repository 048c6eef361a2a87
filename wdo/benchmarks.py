"""Standard test functions, vectorized (P, D) -> (P,), each with an optional shift.

WDO's gravity term pulls parcels toward the centre of the domain, so the
unshifted functions (optimum at the centre) flatter it and hide bugs: test on
shifted ones.  ``shift`` (scalar or (D,)) is where the optimum moves to; every
function's minimum value is 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

_SCHWEFEL_OPT = 420.968746


def sphere(x, shift=0.0):
    z = np.asarray(x) - shift
    return np.sum(z * z, axis=-1)


def rastrigin(x, shift=0.0):
    z = np.asarray(x) - shift
    return 10.0 * z.shape[-1] + np.sum(z * z - 10.0 * np.cos(2.0 * np.pi * z), axis=-1)


def rosenbrock(x, shift=0.0):
    z = np.asarray(x) - shift + 1.0  # the classic optimum at ones moves to ``shift``
    return np.sum(100.0 * (z[..., 1:] - z[..., :-1] ** 2) ** 2 + (1.0 - z[..., :-1]) ** 2, axis=-1)


def ackley(x, shift=0.0):
    z = np.asarray(x) - shift
    d = z.shape[-1]
    return (
        -20.0 * np.exp(-0.2 * np.sqrt(np.sum(z * z, axis=-1) / d))
        - np.exp(np.sum(np.cos(2.0 * np.pi * z), axis=-1) / d)
        + 20.0
        + np.e
    )


def griewank(x, shift=0.0):
    z = np.asarray(x) - shift
    i = np.sqrt(np.arange(1, z.shape[-1] + 1))
    return 1.0 + np.sum(z * z, axis=-1) / 4000.0 - np.prod(np.cos(z / i), axis=-1)


def schwefel(x, shift=0.0):
    """Schwefel 2.26; unshifted its optimum is at 420.97 in every dimension,
    and ``shift`` moves it to ``shift`` instead."""
    z = np.asarray(x) - shift + _SCHWEFEL_OPT
    return 418.9828872724339 * z.shape[-1] - np.sum(z * np.sin(np.sqrt(np.abs(z))), axis=-1)


@dataclass(frozen=True)
class TestFunction:
    """A test function with its usual domain [lower, upper]^D and the default
    shift used for benchmarking (optimum moved off the centre)."""

    name: str
    fun: Callable
    lower: float
    upper: float
    default_shift: float

    def __call__(self, x, shift=None):
        return self.fun(x, self.default_shift if shift is None else shift)

    def bounds(self, dim: int) -> tuple[np.ndarray, np.ndarray]:
        return np.full(dim, self.lower), np.full(dim, self.upper)


FUNCTIONS = {
    f.name: f
    for f in (
        TestFunction("sphere", sphere, -5.12, 5.12, 2.0),
        TestFunction("rastrigin", rastrigin, -5.12, 5.12, 2.0),
        TestFunction("rosenbrock", rosenbrock, -5.0, 10.0, 3.0),
        TestFunction("ackley", ackley, -32.768, 32.768, 10.0),
        TestFunction("griewank", griewank, -600.0, 600.0, 150.0),
        TestFunction("schwefel", schwefel, -500.0, 500.0, -300.0),
    )
}
