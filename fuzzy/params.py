"""The 30-parameter layout of the controller and the paper's presets.

Layout (fixed, used by every part of the project): variables in the order
``d_f, d_l, d_r, m_r, m_l``; for each, the terms Near/Low then Far/High; for
each term ``a, b, c``.  ``index = 6 * variable + 3 * term + k``.
"""

from __future__ import annotations

import os
from typing import Mapping

import numpy as np
import pandas as pd
import yaml

INPUTS = ("d_f", "d_l", "d_r")
OUTPUTS = ("m_r", "m_l")
VARIABLES = INPUTS + OUTPUTS
INPUT_TERMS = ("near", "far")
OUTPUT_TERMS = ("low", "high")
MF_PARAMS = ("a", "b", "c")

INPUT_RANGE_CM = (20.0, 150.0)
OUTPUT_RANGE_CM_S = (6.7, 16.7)
N_PARAMS = 30


def terms_of(variable: str) -> tuple[str, str]:
    """The two term names of ``variable`` (``near, far`` or ``low, high``)."""
    return INPUT_TERMS if variable in INPUTS else OUTPUT_TERMS


def param_index(variable: str, term: str, k: str) -> int:
    """Position of one parameter in the 30-vector, e.g. ``('d_f', 'near', 'a') -> 0``."""
    v = VARIABLES.index(variable)
    t = terms_of(variable).index(term)
    return 6 * v + 3 * t + MF_PARAMS.index(k)


PARAM_NAMES: tuple[str, ...] = tuple(f"{v}.{t}.{k}" for v in VARIABLES for t in terms_of(v) for k in MF_PARAMS)


def _from_rows(rows: Mapping[str, tuple[tuple[float, float, float], tuple[float, float, float]]]):
    theta = np.empty(N_PARAMS)
    for v, (first, second) in rows.items():
        i = 6 * VARIABLES.index(v)
        theta[i : i + 3] = first
        theta[i + 3 : i + 6] = second
    return theta


#: Tables 2 and 3: the controller before tuning.
PAPER_INITIAL = _from_rows(
    {
        "d_f": ((65, 2.5, 20), (65, 2.5, 150)),
        "d_l": ((65, 2.5, 20), (65, 2.5, 150)),
        "d_r": ((65, 2.5, 20), (65, 2.5, 150)),
        "m_r": ((5, 2.5, 6.7), (5, 2.5, 16.7)),
        "m_l": ((5, 2.5, 6.7), (5, 2.5, 16.7)),
    }
)

#: Tables 4 and 5 as published.  Table 4's first block is printed "d_r" but is
#: d_f.  Two output centres lie below the paper's own bound [6.7, 16.7]:
#: ``m_r.low.c = 6.515`` and ``m_l.low.c = 5.96``; both are kept as published.
PAPER_TUNED = _from_rows(
    {
        "d_f": ((55.11, 2.14, 25), (59.6, 1.88, 149.4)),
        "d_l": ((58.3, 2.44, 22.4), (62.41, 1.76, 148.3)),
        "d_r": ((57.42, 2.33, 23.1), (60.29, 1.55, 148.9)),
        "m_r": ((3.61, 2.601, 6.515), (4.22, 2.14, 16.2)),
        "m_l": ((3.97, 2.21, 5.96), (4.32, 2.96, 16.4)),
    }
)

#: The paper's tuning bounds per kind of variable, ((low a, b, c), (high a, b, c)): inputs a in
#: [30, 65], b in [1, 3.5], c in [20, 150]; outputs a in [2, 5], b in [1, 3.5], c in [6.7, 16.7].
INPUT_BOUNDS = ((30.0, 1.0, 20.0), (65.0, 3.5, 150.0))
OUTPUT_BOUNDS = ((2.0, 1.0, 6.7), (5.0, 3.5, 16.7))


def bounds(input_bounds=INPUT_BOUNDS, output_bounds=OUTPUT_BOUNDS) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper (30,) vectors from per-kind bounds, alike for every term of a kind.

    Parameters
    ----------
    input_bounds, output_bounds : ((low a, b, c), (high a, b, c))
        Bounds of the inputs' and of the outputs' membership functions.

    Raises
    ------
    ValueError
        A bound that is not finite, a low not below its high, or an ``a`` or ``b`` bound <= 0.
    """
    for kind, (low, high) in (("input", input_bounds), ("output", output_bounds)):
        for k, lo, hi in zip(MF_PARAMS, low, high, strict=True):
            if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
                raise ValueError(f"{kind} {k} bounds must be finite with low < high, got [{lo}, {hi}]")
            if k in ("a", "b") and lo <= 0:
                raise ValueError(f"{kind} {k} bounds must stay > 0, got [{lo}, {hi}]")
    (in_lo, in_hi), (out_lo, out_hi) = input_bounds, output_bounds
    lower = _from_rows({v: ((in_lo, in_lo) if v in INPUTS else (out_lo, out_lo)) for v in VARIABLES})
    upper = _from_rows({v: ((in_hi, in_hi) if v in INPUTS else (out_hi, out_hi)) for v in VARIABLES})
    return lower, upper


LOWER, UPPER = bounds()

for _preset in (PAPER_INITIAL, PAPER_TUNED, LOWER, UPPER):
    _preset.setflags(write=False)


def validate_theta(theta) -> np.ndarray:
    """Check a parameter vector or batch and return it as a (P, 30) float array.

    Parameters
    ----------
    theta : array_like, shape (30,) or (P, 30)

    Raises
    ------
    ValueError
        Wrong shape, a NaN or infinite value, or a non-positive ``a`` or ``b``;
        the message names the offending parameter.
    """
    arr = np.asarray(theta, dtype=np.float64)
    if arr.ndim not in (1, 2) or arr.shape[-1] != N_PARAMS:
        raise ValueError(f"theta must have shape (30,) or (P, 30), got {arr.shape}")
    batch = np.atleast_2d(arr)
    bad = ~np.isfinite(batch)
    if bad.any():
        p, i = np.argwhere(bad)[0]
        raise ValueError(f"theta has a non-finite value: {PARAM_NAMES[i]} = {batch[p, i]} (row {p})")
    ab = np.array([k in ("a", "b") for k in (n.rsplit(".", 1)[1] for n in PARAM_NAMES)])
    nonpos = (batch <= 0) & ab
    if nonpos.any():
        p, i = np.argwhere(nonpos)[0]
        raise ValueError(f"theta has a non-positive width or slope: {PARAM_NAMES[i]} = {batch[p, i]} (row {p})")
    return batch


def theta_to_table(theta) -> pd.DataFrame:
    """A (30,) vector as a table shaped like the paper's Tables 2-5.

    Returns
    -------
    pandas.DataFrame
        Ten rows indexed by (variable, term), columns ``a, b, c``.
    """
    theta = validate_theta(theta)
    if theta.shape[0] != 1:
        raise ValueError("theta_to_table takes one parameter vector of shape (30,)")
    index = pd.MultiIndex.from_tuples([(v, t) for v in VARIABLES for t in terms_of(v)], names=["variable", "term"])
    return pd.DataFrame(theta.reshape(10, 3), index=index, columns=list(MF_PARAMS))


def theta_from_table(table: pd.DataFrame) -> np.ndarray:
    """Inverse of :func:`theta_to_table`; rows may come in any order."""
    missing = [(v, t) for v in VARIABLES for t in terms_of(v) if (v, t) not in table.index]
    if missing:
        raise ValueError(f"parameter table lacks rows {missing}")
    theta = np.array([table.loc[(v, t), k] for v in VARIABLES for t in terms_of(v) for k in MF_PARAMS], float)
    return validate_theta(theta)[0]


def theta_to_dict(theta) -> dict:
    """A (30,) vector as a nested mapping ``{variable: {term: {a, b, c}}}``."""
    table = theta_to_table(theta)
    return {v: {t: {k: float(table.loc[(v, t), k]) for k in MF_PARAMS} for t in terms_of(v)} for v in VARIABLES}


def theta_from_dict(mapping: Mapping) -> np.ndarray:
    """Inverse of :func:`theta_to_dict`; a missing or unknown key raises ``ValueError``."""
    unknown = set(mapping) - set(VARIABLES)
    if unknown:
        raise ValueError(f"unknown fuzzy variable(s) {sorted(unknown)}; expected {list(VARIABLES)}")
    theta = np.empty(N_PARAMS)
    for name in PARAM_NAMES:
        v, t, k = name.split(".")
        try:
            theta[param_index(v, t, k)] = float(mapping[v][t][k])
        except (KeyError, TypeError):
            raise ValueError(f"parameter mapping lacks {name}") from None
    return validate_theta(theta)[0]


def theta_to_yaml(theta) -> str:
    """YAML text of :func:`theta_to_dict` (floats round-trip exactly)."""
    return yaml.safe_dump(theta_to_dict(theta), sort_keys=False)


def theta_from_yaml(source: str | os.PathLike) -> np.ndarray:
    """Read a parameter vector from YAML text or a ``.yaml`` file path."""
    text = source
    if isinstance(source, os.PathLike) or (
        isinstance(source, str) and "\n" not in source and source.endswith((".yaml", ".yml"))
    ):
        with open(source, encoding="utf-8") as fh:
            text = fh.read()
    data = yaml.safe_load(text)
    if not isinstance(data, Mapping):
        raise ValueError("parameter YAML must be a mapping {variable: {term: {a, b, c}}}")
    return theta_from_dict(data)
