"""Interval type-2 fuzzy systems: any inputs, outputs and rules, Mamdani or zero-order Sugeno, batched and
compiled like the type-1 engine (:mod:`fuzzy.system`).

Each input term is an interval type-2 set, given by its lower and upper membership functions
(``membership``):

- ``bell_width``: bells of widths a (1 - fou) and a (1 + fou) (parameters a, b, c, fou);
- ``bell_centre``: a bell whose centre lies anywhere in c -/+ fou a (a, b, c, fou);
- ``gauss_width``: Gaussians of widths sigma (1 -/+ fou) (sigma, c, fou);
- ``gauss_centre``: a Gaussian whose centre lies in c -/+ fou sigma (sigma, c, fou).

The footprint of uncertainty fou is in [0, 1); at 0 the set is type-1.  A rule fires over an interval: the AND
of the lower grades to that of the upper ones.  The output is the centre of sets type-reduced
(``type_reduction``): ``karnik_mendel``, the midpoint of the Karnik-Mendel interval [y_l, y_r], or
``nie_tan``, the average weighted by the middle of each rule's interval.  A Mamdani output term enters by its
centre c; a Sugeno rule by its constant.  With every fou 0 both give the type-1 weighted average.

Parameters are one flat vector (:meth:`Type2System.names`): each input's terms' parameters in order, then
each Mamdani output's terms' centres, or each Sugeno rule's constants, one per output.  :func:`it2sfls` is
the paper's controller with its bells given a footprint.

Hand-written (numba) because the navigators call it per robot and step inside compiled loops
(:data:`firing_intervals` and :data:`type_reduce` are the pieces they compose); PyIT2FLS, the test suite's
reference, evaluates one sample at a time in Python.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _type2
from .system import KINDS, Variable, batched_inputs, freeze_rules, from_rules

MEMBERSHIPS = ("bell_width", "bell_centre", "gauss_width", "gauss_centre")  # the order of fuzzy._type2's codes
TYPE_REDUCTIONS = ("karnik_mendel", "nie_tan")
AND_OPS = ("min", "product")
TERM_PARAMS = {"bell": ("a", "b", "c", "fou"), "gauss": ("sigma", "c", "fou")}
FOU_MAX = 0.95  # the widest footprint the bounds allow: a lower width of 5 % of the upper
# the compiled pieces a policy step composes (``sim.policies.type2``): rules' firing intervals, type reduction
firing_intervals = _type2.firing_intervals
type_reduce = _type2.type_reduce


@dataclass(frozen=True, eq=False)
class Type2System:
    """An interval type-2 system's structure; its parameters are a separate flat vector (module docstring).

    Attributes
    ----------
    inputs, outputs : tuple of :class:`fuzzy.system.Variable`
    antecedents : numpy.ndarray, shape (R, I), int
        Term index per input, -1 for "any".
    consequents : numpy.ndarray, shape (R, O), int
        Output term per rule (Mamdani; ignored for Sugeno).
    kind, membership, type_reduction, and_op : str
    """

    inputs: tuple
    outputs: tuple
    antecedents: np.ndarray
    consequents: np.ndarray
    kind: str = "mamdani"
    membership: str = "bell_width"
    type_reduction: str = "karnik_mendel"
    and_op: str = "min"

    def __post_init__(self):
        for name, value, options in (
            ("kind", self.kind, KINDS),
            ("membership", self.membership, MEMBERSHIPS),
            ("type_reduction", self.type_reduction, TYPE_REDUCTIONS),
            ("and_op", self.and_op, AND_OPS),
        ):
            if value not in options:
                raise ValueError(f"{name} must be one of {list(options)}, got {value!r}")
        freeze_rules(self)

    @classmethod
    def from_rules(cls, inputs, outputs, rules, **options) -> tuple["Type2System", np.ndarray | None]:
        """A system from rules in :func:`fuzzy.system.from_rules`'s data form; returns it and, for Sugeno, the
        rules' starting constants (R, O)."""
        base, constants = from_rules(inputs, outputs, rules, kind=options.get("kind", "mamdani"))
        return cls(base.inputs, base.outputs, base.antecedents, base.consequents, **options), constants

    # ---- the parameter layout ---------------------------------------------------------------------------
    @property
    def shape(self) -> str:
        return self.membership.split("_")[0]

    @property
    def n_rules(self) -> int:
        return self.antecedents.shape[0]

    def names(self) -> tuple[str, ...]:
        """Every parameter's name, in the vector's order (``d_f.near.a``, ..., ``d_f.near.fou``, ..., ``m_r.low.c``)."""
        names = [f"{v.name}.{t}.{k}" for v in self.inputs for t in v.terms for k in TERM_PARAMS[self.shape]]
        if self.kind == "mamdani":
            names += [f"{v.name}.{t}.c" for v in self.outputs for t in v.terms]
        else:
            names += [f"rule{r}.{v.name}" for r in range(self.n_rules) for v in self.outputs]
        return tuple(names)

    @property
    def n_params(self) -> int:
        return len(self.names())

    @property
    def n_input_params(self) -> int:
        return len(TERM_PARAMS[self.shape]) * sum(len(v.terms) for v in self.inputs)

    def bounds(self, width=(0.05, 1.0), slope=(1.0, 3.5), fou=(0.0, FOU_MAX)) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of every parameter: a width within ``width`` times its variable's span, b within
        ``slope``, a footprint within ``fou``, centres and constants within the variable's range."""
        lower, upper = [], []
        for var in self.inputs:
            span = var.high - var.low
            ranges = {"a": width, "sigma": width, "b": slope, "c": (var.low, var.high), "fou": fou}
            for _ in var.terms:
                for k in TERM_PARAMS[self.shape]:
                    scale = span if k in ("a", "sigma") else 1.0
                    lower.append(ranges[k][0] * scale)
                    upper.append(ranges[k][1] * scale)
        if self.kind == "mamdani":
            for var in self.outputs:
                lower += [var.low] * len(var.terms)
                upper += [var.high] * len(var.terms)
        else:
            lower += [v.low for v in self.outputs] * self.n_rules
            upper += [v.high for v in self.outputs] * self.n_rules
        return np.array(lower), np.array(upper)

    def validate(self, theta) -> np.ndarray:
        """``theta`` (D,) or (P, D) as a (P, D) float64 array; a clear error for a wrong shape, a non-finite
        number, a width or slope not positive or a footprint outside [0, 1)."""
        batch = np.atleast_2d(np.asarray(theta, dtype=np.float64))
        if batch.ndim != 2 or batch.shape[1] != self.n_params:
            raise ValueError(f"theta must have shape ({self.n_params},) or (P, {self.n_params}); got {np.shape(theta)}")
        names = self.names()
        if not np.isfinite(batch).all():
            bad = int(np.flatnonzero(~np.isfinite(batch).any(axis=0))[0])
            raise ValueError(f"theta has a non-finite value at {names[bad]}")
        for k, name in enumerate(names[: self.n_input_params]):
            column, param = batch[:, k], name.rsplit(".", 1)[1]
            if param in ("a", "b", "sigma") and (column <= 0).any():
                raise ValueError(f"theta's {name} must be > 0, got {column.min():g}")
            outside = (column < 0) | (column >= 1)
            if param == "fou" and outside.any():
                raise ValueError(f"theta's {name} (a footprint) must be in [0, 1), got {column[outside][0]:g}")
        return batch

    # ---- tables and inference -----------------------------------------------------------------------------
    def tables(self, theta) -> "Type2Tables":
        """The per-candidate arrays the kernels take, built once for ``theta`` (D,) or (P, D)."""
        return Type2Tables.build(self, self.validate(theta))

    def __call__(self, theta, x) -> np.ndarray:
        """Outputs for inputs ``x`` (N, I) shared by every candidate or (P, N, I) one batch each: (N, O) for one
        theta (D,) and (N, I) inputs, else (P, N, O), in the outputs' units."""
        return self.tables(theta)(x, single=np.ndim(theta) == 1)


@dataclass(frozen=True, eq=False)
class Type2Tables:
    """The arrays of P compiled candidates of one :class:`Type2System`, as :mod:`fuzzy._type2` takes them:
    ``in_params`` (P, I, T, 4), ``n_terms`` (I,), ``lo``, ``hi`` (I,), ``centres`` (P, O, U), ``mid`` (O,)."""

    system: Type2System
    in_params: np.ndarray
    n_terms: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    centres: np.ndarray
    mid: np.ndarray

    @classmethod
    def build(cls, system: Type2System, batch: np.ndarray) -> "Type2Tables":
        P, k = batch.shape[0], len(TERM_PARAMS[system.shape])
        T = max(len(v.terms) for v in system.inputs)
        in_params = np.ones((P, len(system.inputs), T, 4))
        in_params[..., k - 1 :] = 0.0  # padding terms and the Gaussians' spare slot: footprint 0
        at = 0
        for v, var in enumerate(system.inputs):
            n = k * len(var.terms)
            in_params[:, v, : len(var.terms), :k] = batch[:, at : at + n].reshape(P, -1, k)
            at += n
        n_out = len(system.outputs)
        if system.kind == "sugeno":
            centres = batch[:, at:].reshape(P, system.n_rules, n_out).transpose(0, 2, 1)
        else:
            U = max(len(v.terms) for v in system.outputs)
            centres = np.zeros((P, n_out, U))
            for o, var in enumerate(system.outputs):
                centres[:, o, : len(var.terms)] = batch[:, at : at + len(var.terms)]
                at += len(var.terms)
        return cls(
            system=system,
            in_params=np.ascontiguousarray(in_params),
            n_terms=np.array([len(v.terms) for v in system.inputs], dtype=np.int64),
            lo=np.array([v.low for v in system.inputs], dtype=np.float64),
            hi=np.array([v.high for v in system.inputs], dtype=np.float64),
            centres=np.ascontiguousarray(centres),
            mid=np.array([0.5 * (v.low + v.high) for v in system.outputs]),
        )

    @property
    def n_candidates(self) -> int:
        return self.in_params.shape[0]

    def __call__(self, x, single: bool = False) -> np.ndarray:
        s = self.system
        arr, one = batched_inputs(x, s.inputs, self.n_candidates)
        out = np.empty((max(arr.shape[0], self.n_candidates), arr.shape[1], len(s.outputs)))
        _type2.infer_batch(
            arr, self.lo, self.hi, self.in_params, self.n_terms, MEMBERSHIPS.index(s.membership), s.antecedents,
            s.and_op == "product", s.consequents, self.centres, self.mid, TYPE_REDUCTIONS.index(s.type_reduction),
            out,
        )  # fmt: skip
        return out[0] if single and one else out


def it2sfls(rules=None, *, membership="bell_width", type_reduction="karnik_mendel", and_op="min") -> Type2System:
    """The paper's T1-SFLS (Table 1 by default) with a footprint on each input bell: inputs d_f, d_l, d_r
    (near, far), outputs m_r, m_l (low, high), parameters :func:`it2sfls_theta` builds."""
    from .params import INPUT_RANGE_CM, INPUT_TERMS, INPUTS, OUTPUT_RANGE_CM_S, OUTPUT_TERMS, OUTPUTS
    from .rules import PAPER_RULES, parse_rules

    base = parse_rules(PAPER_RULES if rules is None else rules)
    return Type2System(
        tuple(Variable(n, *INPUT_RANGE_CM, INPUT_TERMS) for n in INPUTS),
        tuple(Variable(n, *OUTPUT_RANGE_CM_S, OUTPUT_TERMS) for n in OUTPUTS),
        base.antecedents,
        base.consequents,
        membership=membership,
        type_reduction=type_reduction,
        and_op=and_op,
    )


def it2sfls_theta(theta, fou) -> np.ndarray:
    """:func:`it2sfls`'s parameters (28,) from the T1-SFLS's (30,) (:mod:`fuzzy.params`) and a footprint per
    input term (6,) or one for all: each input bell's a, b, c, fou, then the output terms' centres.
    ``(P, 30)`` and ``(P, 6)`` give ``(P, 28)``."""
    theta = np.asarray(theta, dtype=np.float64)
    one = theta.ndim == 1
    theta = np.atleast_2d(theta)
    bells = theta[:, :18].reshape(-1, 6, 3)
    fou = np.broadcast_to(np.asarray(fou, dtype=np.float64), (theta.shape[0], 6))
    inputs = np.concatenate([bells, fou[..., None]], axis=-1).reshape(-1, 24)
    centres = theta[:, 18:].reshape(-1, 4, 3)[..., 2]
    out = np.concatenate([inputs, centres], axis=1)
    return out[0] if one else out
