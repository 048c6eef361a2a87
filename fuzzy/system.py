"""A general fuzzy system: any inputs and outputs, any terms, rules as data, Mamdani or zero-order Sugeno.

Every membership function is a generalized bell (a, b, c).  A rule names a term for some of the inputs
(the others are "any") and one consequent per output: an output term (Mamdani) or, for a Sugeno system,
its own tunable constant.  Defuzzification: ``weighted_average`` (the firing-weighted mean of the
consequents' centres, the paper's equation 8) or, for Mamdani, ``centroid`` (of the max-aggregated,
min-clipped output sets, as ``skfuzzy.control`` computes it).

Parameters of a system are one flat vector (:meth:`FuzzySystem.names`, :meth:`FuzzySystem.bounds`):
each input's terms' a, b, c in order, then each Mamdani output's terms' a, b, c, or each Sugeno rule's
constants, one per output.  :func:`t1sfls` is the paper's controller in this form, with the layout and
the outputs of :func:`fuzzy.evaluate`, bit for bit.

A rule in data form::

    {"if": {"d_f": "near", "bearing": "left"}, "then": {"turn": "left"}}      # Mamdani
    {"if": {"d_f": "near", "bearing": "left"}, "then": {"turn": 0.8}}         # Sugeno: the constant's start
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, NamedTuple, Sequence

import numpy as np
from numba import njit

from . import _system
from .membership import gbell

KINDS = ("mamdani", "sugeno")
DEFUZZ_MODES = ("weighted_average", "centroid")
AND_OPS = ("min", "product")


@dataclass(frozen=True)
class Variable:
    """A linguistic variable: ``name``, its range ``low``..``high`` (inputs are clipped to it) and its
    ``terms`` in order."""

    name: str
    low: float
    high: float
    terms: tuple[str, ...]

    def __post_init__(self):
        if not (np.isfinite(self.low) and np.isfinite(self.high) and self.low < self.high):
            raise ValueError(f"variable {self.name!r}: needs a finite range low < high, got {self.low}..{self.high}")
        if len(self.terms) < 1 or len(set(self.terms)) != len(self.terms):
            raise ValueError(f"variable {self.name!r}: needs distinct term names, got {self.terms!r}")
        object.__setattr__(self, "terms", tuple(self.terms))


def freeze_rules(system) -> None:
    """Check a system's rules against its variables (a clear error for a term it does not have), and store
    them as read-only int64 arrays, its variables as tuples; a Sugeno rule r's consequent is "term" r."""
    ante = np.ascontiguousarray(system.antecedents, dtype=np.int64)
    cons = np.ascontiguousarray(system.consequents, dtype=np.int64)
    n_in, n_out = len(system.inputs), len(system.outputs)
    if ante.ndim != 2 or ante.shape[1] != n_in or ante.shape[0] == 0 or cons.shape != (ante.shape[0], n_out):
        raise ValueError(f"rules need ({n_in} inputs) antecedents and ({n_out} outputs) consequents")
    for v, var in enumerate(system.inputs):
        if ((ante[:, v] < -1) | (ante[:, v] >= len(var.terms))).any():
            raise ValueError(f"a rule names a term of {var.name!r} it does not have")
    if system.kind == "mamdani":
        for o, var in enumerate(system.outputs):
            if ((cons[:, o] < 0) | (cons[:, o] >= len(var.terms))).any():
                raise ValueError(f"a rule names a term of {var.name!r} it does not have")
    else:
        cons = np.repeat(np.arange(ante.shape[0], dtype=np.int64)[:, None], n_out, axis=1)
    for arr in (ante, cons):
        arr.setflags(write=False)
    for name, value in (("antecedents", ante), ("consequents", cons)):
        object.__setattr__(system, name, value)
    object.__setattr__(system, "inputs", tuple(system.inputs))
    object.__setattr__(system, "outputs", tuple(system.outputs))


@dataclass(frozen=True, eq=False)
class FuzzySystem:
    """A fuzzy system's structure; its parameters are a separate flat vector (module docstring).

    Attributes
    ----------
    inputs, outputs : tuple of :class:`Variable`
    antecedents : numpy.ndarray, shape (R, I), int
        Term index per input, -1 for "any".
    consequents : numpy.ndarray, shape (R, O), int
        Output term per rule (Mamdani); for Sugeno, rule r's constant is "term" r.
    kind, defuzz, and_op : str
    resolution : int
        Points of each output's sampled universe (centroid only).
    """

    inputs: tuple
    outputs: tuple
    antecedents: np.ndarray
    consequents: np.ndarray
    kind: str = "mamdani"
    defuzz: str = "weighted_average"
    and_op: str = "min"
    resolution: int = 1001

    def __post_init__(self):
        for name, value, options in (("kind", self.kind, KINDS), ("defuzz", self.defuzz, DEFUZZ_MODES)):
            if value not in options:
                raise ValueError(f"{name} must be one of {list(options)}, got {value!r}")
        if self.and_op not in AND_OPS:
            raise ValueError(f"and_op must be one of {list(AND_OPS)}, got {self.and_op!r}")
        if self.kind == "sugeno" and self.defuzz != "weighted_average":
            raise ValueError("a Sugeno system defuzzifies by weighted_average")
        freeze_rules(self)

    # ---- the parameter layout ---------------------------------------------------------------------------
    @property
    def n_rules(self) -> int:
        return self.antecedents.shape[0]

    def names(self) -> tuple[str, ...]:
        """Every parameter's name, in the vector's order (``d_f.near.a``, ..., ``rule3.turn``)."""
        names = [f"{v.name}.{t}.{k}" for v in self.inputs for t in v.terms for k in "abc"]
        if self.kind == "mamdani":
            names += [f"{v.name}.{t}.{k}" for v in self.outputs for t in v.terms for k in "abc"]
        else:
            names += [f"rule{r}.{v.name}" for r in range(self.n_rules) for v in self.outputs]
        return tuple(names)

    @property
    def n_params(self) -> int:
        return len(self.names())

    @property
    def n_input_params(self) -> int:
        return 3 * sum(len(v.terms) for v in self.inputs)

    def bounds(self, width=(0.05, 1.0), slope=(1.0, 3.5)) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of every parameter: a within ``width`` times its variable's span, b within ``slope``,
        c and Sugeno constants within the variable's range."""
        lower, upper = [], []
        for var in self.inputs + (self.outputs if self.kind == "mamdani" else ()):
            span = var.high - var.low
            for _ in var.terms:
                lower += [width[0] * span, slope[0], var.low]
                upper += [width[1] * span, slope[1], var.high]
        if self.kind == "sugeno":
            for _ in range(self.n_rules):
                lower += [v.low for v in self.outputs]
                upper += [v.high for v in self.outputs]
        return np.array(lower), np.array(upper)

    def validate(self, theta) -> np.ndarray:
        """``theta`` (D,) or (P, D) as a (P, D) float64 array; a clear error for a wrong shape, a non-finite
        number or a bell without positive a and b."""
        batch = np.atleast_2d(np.asarray(theta, dtype=np.float64))
        if batch.ndim != 2 or batch.shape[1] != self.n_params:
            raise ValueError(f"theta must have shape ({self.n_params},) or (P, {self.n_params}); got {np.shape(theta)}")
        if not np.isfinite(batch).all():
            bad = int(np.flatnonzero(~np.isfinite(batch).any(axis=0))[0])
            raise ValueError(f"theta has a non-finite value at {self.names()[bad]}")
        bells = self.n_input_params + (3 * sum(len(v.terms) for v in self.outputs) if self.kind == "mamdani" else 0)
        ab = batch[:, :bells].reshape(batch.shape[0], -1, 3)[..., :2]
        if (ab <= 0).any():
            raise ValueError("every bell needs a > 0 and b > 0")
        return batch

    # ---- tables and inference -----------------------------------------------------------------------------
    def tables(self, theta) -> "SystemTables":
        """The per-candidate arrays the kernels take, built once for ``theta`` (D,) or (P, D)."""
        return SystemTables.build(self, self.validate(theta))

    def __call__(self, theta, x) -> np.ndarray:
        """Outputs for inputs ``x`` (N, I) shared by every candidate or (P, N, I) one batch each.

        Returns (N, O) for one theta (D,) and (N, I) inputs, else (P, N, O), in the outputs' units.
        """
        return self.tables(theta)(x, single=np.ndim(theta) == 1)


def batched_inputs(x, inputs, n_candidates: int) -> tuple[np.ndarray, bool]:
    """Inputs ``x`` (N, I) or (P, N, I) as a contiguous (Q, N, I) float64 array, and whether they were (N, I);
    a clear error for a wrong shape, a non-finite input (named by its variable of ``inputs``) or a number of
    candidate rows that is neither 1 nor ``n_candidates``."""
    arr = np.asarray(x, dtype=np.float64)
    n_in = len(inputs)
    if arr.ndim not in (2, 3) or arr.shape[-1] != n_in:
        raise ValueError(f"x must have shape (N, {n_in}) or (P, N, {n_in}); got {arr.shape}")
    if not np.isfinite(arr).all():
        idx = np.unravel_index(int(np.flatnonzero(~np.isfinite(arr))[0]), arr.shape)
        name = inputs[idx[-1]].name
        raise ValueError(f"x has a non-finite {name} at index {tuple(int(i) for i in idx)}: {arr[idx]}")
    one = arr.ndim == 2
    arr = np.ascontiguousarray(arr[None] if one else arr)
    if arr.shape[0] not in (1, n_candidates) and n_candidates != 1:
        raise ValueError(f"x has {arr.shape[0]} candidate rows but theta has {n_candidates}")
    return arr, one


@dataclass(frozen=True, eq=False)
class SystemTables:
    """The arrays of P compiled candidates of one :class:`FuzzySystem` (see :mod:`fuzzy._system`)."""

    system: FuzzySystem
    theta: np.ndarray  # (P, D) the parameter vectors
    in_params: np.ndarray  # (P, I, T, 3)
    n_terms: np.ndarray  # (I,)
    lo: np.ndarray  # (I,)
    hi: np.ndarray  # (I,)
    centres: np.ndarray  # (P, O, U)
    mid: np.ndarray  # (O,)
    fast_pow: bool
    universes: np.ndarray  # (O, K), K = 0 unless centroid
    out_mf: np.ndarray  # (P, O, U, K)

    @classmethod
    def build(cls, system: FuzzySystem, batch: np.ndarray) -> "SystemTables":
        P = batch.shape[0]
        T = max(len(v.terms) for v in system.inputs)
        in_params = np.ones((P, len(system.inputs), T, 3))
        at = 0
        for v, var in enumerate(system.inputs):
            k = 3 * len(var.terms)
            in_params[:, v, : len(var.terms)] = batch[:, at : at + k].reshape(P, -1, 3)
            at += k
        n_out = len(system.outputs)
        universes = np.zeros((n_out, 0))
        out_mf = np.zeros((P, n_out, 1, 0))
        if system.kind == "sugeno":
            centres = batch[:, at:].reshape(P, system.n_rules, n_out).transpose(0, 2, 1)
        else:
            U = max(len(v.terms) for v in system.outputs)
            abc = np.zeros((P, n_out, U, 3))
            abc[..., 0] = abc[..., 1] = 1.0
            for o, var in enumerate(system.outputs):
                k = 3 * len(var.terms)
                abc[:, o, : len(var.terms)] = batch[:, at : at + k].reshape(P, -1, 3)
                at += k
            centres = abc[..., 2]
            if system.defuzz == "centroid":
                universes = np.stack([np.linspace(v.low, v.high, system.resolution) for v in system.outputs])
                out_mf = gbell(universes[None, :, None], abc[..., 0:1], abc[..., 1:2], abc[..., 2:3])
                for o, var in enumerate(system.outputs):
                    out_mf[:, o, len(var.terms) :] = 0.0  # padding terms: no rule names them
        n_terms = np.array([len(v.terms) for v in system.inputs], dtype=np.int64)
        b = in_params[..., 1]
        used = np.arange(T)[None, :] < n_terms[:, None]
        return cls(
            system=system,
            theta=batch,
            in_params=np.ascontiguousarray(in_params),
            n_terms=n_terms,
            lo=np.array([v.low for v in system.inputs], dtype=np.float64),
            hi=np.array([v.high for v in system.inputs], dtype=np.float64),
            centres=np.ascontiguousarray(centres),
            mid=np.array([0.5 * (v.low + v.high) for v in system.outputs]),
            fast_pow=bool((b[:, used] >= 0.5).all()),
            universes=np.ascontiguousarray(universes),
            out_mf=np.ascontiguousarray(out_mf),
        )

    @property
    def n_candidates(self) -> int:
        return self.in_params.shape[0]

    def compiled(self) -> "Compiled":
        """The arrays numba code infers with (:func:`infer_row`); weighted-average systems only."""
        s = self.system
        if s.defuzz != "weighted_average":
            raise ValueError("compiled inference is weighted-average; this system defuzzifies by centroid")
        return Compiled(
            self.in_params, self.n_terms, self.lo, self.hi, s.antecedents, s.and_op == "product",
            s.consequents, self.centres, self.mid, self.fast_pow,
        )  # fmt: skip

    def __call__(self, x, single: bool = False) -> np.ndarray:
        arr, one = batched_inputs(x, self.system.inputs, self.n_candidates)
        out = np.empty((max(arr.shape[0], self.n_candidates), arr.shape[1], len(self.system.outputs)))
        s = self.system
        product = s.and_op == "product"
        head = (arr, self.lo, self.hi, self.in_params, self.n_terms, self.fast_pow, s.antecedents, product)
        if s.defuzz == "centroid":
            _system.infer_centroid_batch(*head, s.consequents, self.universes, self.out_mf, self.mid, out)
        else:
            _system.infer_batch(*head, s.consequents, self.centres, self.mid, out)
        return out[0] if single and one else out


class Compiled(NamedTuple):
    """P candidates of a weighted-average system as numba code takes them (:meth:`SystemTables.compiled`):
    ``in_params`` (P, I, T, 3), ``n_terms`` (I,), ``lo``, ``hi`` (I,) the inputs' ranges, ``antecedents``
    (R, I), ``product`` (the AND), ``consequents`` (R, O), ``centres`` (P, O, U), ``mid`` (O,), ``fast_pow``."""

    in_params: np.ndarray
    n_terms: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    antecedents: np.ndarray
    product: bool
    consequents: np.ndarray
    centres: np.ndarray
    mid: np.ndarray
    fast_pow: bool


@njit(cache=True, inline="always")
def scratch_size(system):
    """The scratch :func:`infer_row` needs for ``system`` (a :class:`Compiled`): I * T + R + O * U values."""
    _, n_in, n_terms, _ = system.in_params.shape
    _, n_out, n_centres = system.centres.shape
    return n_in * n_terms + system.antecedents.shape[0] + n_out * n_centres


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def infer_row(system, q, x, scratch, out):
    """Weighted-average inference of candidate ``q`` of ``system`` (a :class:`Compiled`; row 0 when it has
    one) from numba code: inputs ``x`` (I,), ``scratch`` (:func:`scratch_size`,), outputs ``out`` (O,)."""
    _, n_in, n_terms, _ = system.in_params.shape
    _, n_out, n_centres = system.centres.shape
    rules = system.antecedents.shape[0]
    grades = scratch[: n_in * n_terms].reshape((n_in, n_terms))
    strengths = scratch[n_in * n_terms : n_in * n_terms + rules]
    sums = scratch[n_in * n_terms + rules : n_in * n_terms + rules + n_out * n_centres].reshape((n_out, n_centres))
    _system.infer_one(
        x, system.lo, system.hi, system.in_params[q], system.n_terms, system.fast_pow, system.antecedents,
        system.product, system.consequents, system.centres[q], system.mid, grades, strengths, sums, out,
    )  # fmt: skip


def from_rules(
    inputs: Sequence[Variable], outputs: Sequence[Variable], rules: Sequence[Mapping], **options
) -> tuple[FuzzySystem, np.ndarray | None]:
    """A system from rules in data form (module docstring).  Returns the system and, for Sugeno, the
    rules' starting constants (R, O) (None for Mamdani)."""
    inputs, outputs = tuple(inputs), tuple(outputs)
    sugeno = options.get("kind", "mamdani") == "sugeno"
    ante = np.full((len(rules), len(inputs)), -1, dtype=np.int64)
    cons = np.zeros((len(rules), len(outputs)), dtype=np.int64)
    constants = np.zeros((len(rules), len(outputs)))
    by_name = {v.name: i for i, v in enumerate(inputs)}
    for r, rule in enumerate(rules):
        if not isinstance(rule, Mapping) or set(rule) != {"if", "then"}:
            raise ValueError(f"rule {r}: expected a mapping with keys 'if' and 'then', got {rule!r}")
        for name, term in rule["if"].items():
            if name not in by_name or term not in inputs[by_name[name]].terms:
                raise ValueError(f"rule {r}: no input term {name}={term!r}")
            ante[r, by_name[name]] = inputs[by_name[name]].terms.index(term)
        if set(rule["then"]) != {v.name for v in outputs}:
            raise ValueError(f"rule {r}: 'then' must name every output {[v.name for v in outputs]}")
        for o, var in enumerate(outputs):
            value = rule["then"][var.name]
            if sugeno:
                constants[r, o] = float(value)
            elif value in var.terms:
                cons[r, o] = var.terms.index(value)
            else:
                raise ValueError(f"rule {r}: {var.name} has no term {value!r}")
    system = FuzzySystem(inputs, outputs, ante, cons, **options)
    return system, (constants if sugeno else None)


def t1sfls(rules=None, *, defuzz: str = "weighted_average", and_op: str = "min", resolution: int = 1001) -> FuzzySystem:
    """The paper's T1-SFLS (Table 1 by default) as a general system: parameters in the layout of
    :mod:`fuzzy.params`, outputs those of :func:`fuzzy.evaluate`."""
    from .params import INPUT_RANGE_CM, INPUT_TERMS, INPUTS, OUTPUT_RANGE_CM_S, OUTPUT_TERMS, OUTPUTS
    from .rules import PAPER_RULES, parse_rules

    base = parse_rules(PAPER_RULES if rules is None else rules)
    return FuzzySystem(
        tuple(Variable(n, *INPUT_RANGE_CM, INPUT_TERMS) for n in INPUTS),
        tuple(Variable(n, *OUTPUT_RANGE_CM_S, OUTPUT_TERMS) for n in OUTPUTS),
        base.antecedents,
        base.consequents,
        defuzz=defuzz,
        and_op=and_op,
        resolution=resolution,
    )
