"""Wind Driven Optimization as an ask/tell object.

The update is Bayraktar's reference algorithm (``wdo_matlab_03.m``) to the
letter, vectorized over parcels.  Positions live in the normalized space
[-1, 1]^D; after every evaluation the parcels are sorted by pressure, so row
i (1-based) has rank i, and each velocity becomes::

    u <- (1 - alpha) u - g x + |1 - 1/i| ((x_opt - x) RT) + c u_perm / i

where ``u_perm`` is the parcel's own velocity with its dimensions shuffled by a
fresh random permutation (one per parcel per iteration).  Then u is clipped to
[-u_max, u_max], ``x <- clip(x + u, -1, 1)``, the parcels are evaluated and
re-sorted, and the global best is replaced when the iteration's best is
strictly lower.  No greedy selection: every parcel moves every iteration.

Random draws, in this order, from one ``numpy.random.Generator``: initial
positions ``uniform(-1, 1, (P, D))``, initial velocities
``u_max * uniform(-1, 1, (P, D))``, then per iteration ``random((P, D))``
whose row-wise argsort gives the permutations.  As in the reference, the
initial sort reorders positions only (the initial velocities are i.i.d., so
this is immaterial but kept for fidelity).

Non-finite pressures rank last (as +inf) and never become the best; they are
counted.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass

import numpy as np

COEFFICIENTS = ("RT", "g", "alpha", "c", "u_max")


@dataclass(frozen=True)
class WDOSettings:
    """Coefficients of the update (defaults: the reference values, u_max as the paper)."""

    pop_size: int = 20
    RT: float = 3.0
    g: float = 0.2
    alpha: float = 0.4
    c: float = 0.4
    u_max: float = 0.3

    def __post_init__(self):
        if int(self.pop_size) != self.pop_size or self.pop_size < 2:
            raise ValueError(f"pop_size must be an integer >= 2, got {self.pop_size!r}")
        for name in COEFFICIENTS:
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        if self.u_max <= 0:
            raise ValueError(f"u_max must be > 0, got {self.u_max!r}")


def check_bounds(lower, upper) -> tuple[np.ndarray, np.ndarray]:
    """Bounds as two (D,) float arrays; ValueError unless finite and lower < upper."""
    lo = np.atleast_1d(np.asarray(lower, dtype=np.float64))
    hi = np.atleast_1d(np.asarray(upper, dtype=np.float64))
    if lo.ndim != 1 or lo.shape != hi.shape:
        raise ValueError(f"lower and upper must be 1-D of the same length, got shapes {lo.shape} and {hi.shape}")
    if not (np.isfinite(lo).all() and np.isfinite(hi).all()):
        raise ValueError("lower and upper must be finite")
    bad = np.flatnonzero(lo >= hi)
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"lower must be < upper in every dimension; dimension {i}: {lo[i]} >= {hi[i]}")
    return lo, hi


class WindDrivenOptimizer:
    """WDO, one ``ask`` / ``tell`` per iteration.

    Parameters
    ----------
    lower, upper : array_like (D,)
        Bounds in real units.
    pop_size, RT, g, alpha, c, u_max
        See :class:`WDOSettings`.
    seed : int, numpy.random.Generator or None
    x0 : array_like (k, D) or (D,), optional
        Candidates (real units, inside the bounds) placed as the first rows of
        the initial population; the other rows are drawn as the reference
        draws them (the random stream is the same with or without x0).

    Examples
    --------
    >>> opt = WindDrivenOptimizer([-5] * 3, [5] * 3, seed=1)
    >>> for _ in range(50):
    ...     x = opt.ask()                        # (20, 3) candidates
    ...     opt.tell((x ** 2).sum(axis=1))       # their pressures
    >>> opt.best_fun < 1e-2
    True
    """

    def __init__(
        self,
        lower,
        upper,
        *,
        pop_size=WDOSettings.pop_size,
        RT=WDOSettings.RT,
        g=WDOSettings.g,
        alpha=WDOSettings.alpha,
        c=WDOSettings.c,
        u_max=WDOSettings.u_max,
        seed=None,
        x0=None,
    ):
        self.lower, self.upper = check_bounds(lower, upper)
        self.settings = WDOSettings(pop_size=pop_size, RT=RT, g=g, alpha=alpha, c=c, u_max=u_max)
        self.rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        P, D = self.settings.pop_size, self.lower.size
        self.positions = self.rng.uniform(-1.0, 1.0, (P, D))  # normalized, sorted by pressure once told
        self.velocities = self.settings.u_max * self.rng.uniform(-1.0, 1.0, (P, D))
        self._initial_real = None
        if x0 is not None:
            seeds = np.atleast_2d(np.asarray(x0, dtype=np.float64))
            if seeds.shape[1] != D or seeds.shape[0] > P:
                raise ValueError(f"x0 must have shape (k, {D}) with k <= pop_size={P}, got {seeds.shape}")
            if not np.isfinite(seeds).all() or (seeds < self.lower).any() or (seeds > self.upper).any():
                raise ValueError("x0 rows must be finite and inside [lower, upper]")
            self.positions[: len(seeds)] = 2.0 * (seeds - self.lower) / (self.upper - self.lower) - 1.0
            self._initial_real = seeds
        self.pressures = np.full(P, np.inf)
        self.best_position = None  # normalized
        self.best_fun = np.inf
        self.iteration = -1  # -1: the initial population has not been told yet
        self.nfev = 0
        self.n_nonfinite = 0
        self._asked = False

    # ------------------------------------------------------------------ #
    @property
    def dim(self) -> int:
        return self.lower.size

    @property
    def best_x(self) -> np.ndarray | None:
        """The best candidate so far in real units (None before the first tell)."""
        return None if self.best_position is None else self.to_real(self.best_position)

    def to_real(self, positions: np.ndarray) -> np.ndarray:
        """Normalized positions (..., D) -> real units, as the reference maps them."""
        real = (self.upper - self.lower) * ((positions + 1.0) / 2.0) + self.lower
        return np.clip(real, self.lower, self.upper)  # rounding must not step outside

    def ask(self) -> np.ndarray:
        """The next population to evaluate, (P, D) in real units."""
        if self._asked:
            raise RuntimeError("tell() the pressures of the last ask() first")
        self._asked = True
        if self.iteration < 0:
            real = self.to_real(self.positions)
            if self._initial_real is not None:
                real[: len(self._initial_real)] = self._initial_real
            return real
        self._move()
        return self.to_real(self.positions)

    def _move(self):
        s = self.settings
        x, u = self.positions, self.velocities
        P, D = x.shape
        rank = np.arange(1, P + 1, dtype=np.float64)[:, None]
        perm = np.argsort(self.rng.random((P, D)), axis=1)
        u_perm = np.take_along_axis(u, perm, axis=1)
        u = (
            (1.0 - s.alpha) * u
            - s.g * x
            + np.abs(1.0 - 1.0 / rank) * ((self.best_position - x) * s.RT)
            + (s.c * u_perm / rank)
        )
        u = np.clip(u, -s.u_max, s.u_max)
        self.velocities = u
        self.positions = np.clip(x + u, -1.0, 1.0)

    def tell(self, pressures) -> None:
        """Pressures (P,) of the last ``ask()``: rank, sort and update the best."""
        if not self._asked:
            raise RuntimeError("ask() before tell()")
        p = np.asarray(pressures, dtype=np.float64)
        P = self.settings.pop_size
        if p.shape != (P,):
            raise ValueError(f"fun must return pressures of shape ({P},), got {p.shape}")
        self._asked = False
        finite = np.isfinite(p)
        if not finite.all():
            self.n_nonfinite += int((~finite).sum())
            p = np.where(finite, p, np.inf)
        order = np.argsort(p, kind="stable")
        best_now = int(order[0])
        if p[best_now] < self.best_fun:
            self.best_fun = float(p[best_now])
            self.best_position = self.positions[best_now].copy()
        self.positions = self.positions[order]
        if self.iteration >= 0:  # the reference does not reorder the initial velocities
            self.velocities = self.velocities[order]
        self.pressures = p[order]
        if self.best_position is None:  # nothing finite yet: pull toward the rank-1 parcel
            self.best_position = self.positions[0].copy()
        self.nfev += P
        self.iteration += 1

    # ------------------------------------------------------------------ #
    def state(self) -> dict:
        """Everything needed to continue bit for bit (between a tell and the next ask)."""
        if self._asked:
            raise RuntimeError("a checkpoint is taken between tell() and the next ask()")
        return {
            "lower": self.lower,
            "upper": self.upper,
            "positions": self.positions,
            "velocities": self.velocities,
            "pressures": self.pressures,
            "best_position": np.full(self.dim, np.nan) if self.best_position is None else self.best_position,
            "best_fun": np.float64(self.best_fun),
            "iteration": np.int64(self.iteration),
            "nfev": np.int64(self.nfev),
            "n_nonfinite": np.int64(self.n_nonfinite),
            "settings": json.dumps(self.settings.__dict__),
            "rng_state": json.dumps(self.rng.bit_generator.state),
            "rng_name": type(self.rng.bit_generator).__name__,
        }

    @classmethod
    def from_state(cls, state: dict) -> "WindDrivenOptimizer":
        settings = json.loads(str(state["settings"]))
        bit_generator = getattr(np.random, str(state["rng_name"]))()
        bit_generator.state = json.loads(str(state["rng_state"]))
        opt = cls(state["lower"], state["upper"], seed=np.random.Generator(bit_generator), **settings)
        # __init__ drew a fresh population from the restored generator: put its state back
        bit_generator.state = json.loads(str(state["rng_state"]))
        opt.positions = np.array(state["positions"], dtype=np.float64)
        opt.velocities = np.array(state["velocities"], dtype=np.float64)
        opt.pressures = np.array(state["pressures"], dtype=np.float64)
        best = np.array(state["best_position"], dtype=np.float64)
        opt.best_position = None if np.isnan(best).all() else best
        opt.best_fun = float(state["best_fun"])
        opt.iteration = int(state["iteration"])
        opt.nfev = int(state["nfev"])
        opt.n_nonfinite = int(state["n_nonfinite"])
        return opt


def save_state(path: str | os.PathLike, state: dict, **extra: np.ndarray) -> None:
    """Write a state (and extra arrays) to ``path`` (.npz) atomically: a reader sees the old file or the new."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".wdo-", suffix=".npz", dir=directory)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **state, **extra)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def load_state(path: str | os.PathLike) -> dict:
    """Read a state written by :func:`save_state`."""
    with np.load(os.fspath(path), allow_pickle=False) as data:
        return {k: data[k] for k in data.files}
