"""The rule base as data (the paper's Table 1) and its config-file format.

A rule base is a list of rules, each a mapping::

    {"if": {"d_f": "far", "d_l": "far", "d_r": "far"}, "then": {"m_r": "high", "m_l": "low"}}

or, compactly, a string of the antecedent letters (d_f d_l d_r; N = near,
F = far) and the consequent letters (m_r m_l; L = low, H = high)::

    "FFF -> HL"

Both forms load with :func:`parse_rules`; a YAML list of either is how a user
replaces the paper's rules from a config file.  Every rule names every input
(the paper's rules are complete conjunctions of the three inputs).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping

import numpy as np

from .params import INPUT_TERMS, INPUTS, OUTPUT_TERMS, OUTPUTS

_LETTER_IN = {"N": 0, "F": 1}
_LETTER_OUT = {"L": 0, "H": 1}


@dataclass(frozen=True, eq=False)
class RuleBase:
    """Rules as integer tables.

    Attributes
    ----------
    antecedents : numpy.ndarray, shape (R, 3), int
        Term index per input (0 = near, 1 = far), columns d_f, d_l, d_r.
    consequents : numpy.ndarray, shape (R, 2), int
        Term index per output (0 = low, 1 = high), columns m_r, m_l.
    """

    antecedents: np.ndarray
    consequents: np.ndarray

    def __post_init__(self):
        ante = np.ascontiguousarray(self.antecedents, dtype=np.int64)
        cons = np.ascontiguousarray(self.consequents, dtype=np.int64)
        if ante.ndim != 2 or ante.shape[1] != 3 or cons.shape != (ante.shape[0], 2) or ante.shape[0] == 0:
            raise ValueError(
                f"a rule base needs (R, 3) antecedents and (R, 2) consequents, R >= 1; got {ante.shape}, {cons.shape}"
            )
        if not (np.isin(ante, (0, 1)).all() and np.isin(cons, (0, 1)).all()):
            raise ValueError("rule term indices must be 0 or 1")
        ante.setflags(write=False)
        cons.setflags(write=False)
        object.__setattr__(self, "antecedents", ante)
        object.__setattr__(self, "consequents", cons)

    def __len__(self) -> int:
        return self.antecedents.shape[0]

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, RuleBase)
            and np.array_equal(self.antecedents, other.antecedents)
            and np.array_equal(self.consequents, other.consequents)
        )

    def to_list(self) -> list[dict]:
        """The rules in the mapping form of the module docstring."""
        return [
            {
                "if": {v: INPUT_TERMS[t] for v, t in zip(INPUTS, ante)},
                "then": {v: OUTPUT_TERMS[t] for v, t in zip(OUTPUTS, cons)},
            }
            for ante, cons in zip(self.antecedents.tolist(), self.consequents.tolist())
        ]

    def to_strings(self) -> list[str]:
        """The rules in the compact form, e.g. ``"FFF -> HL"``."""
        return [
            "".join("NF"[t] for t in ante) + " -> " + "".join("LH"[t] for t in cons)
            for ante, cons in zip(self.antecedents.tolist(), self.consequents.tolist())
        ]

    def index_of(self, antecedent: str) -> int:
        """Index of the rule whose antecedent letters are ``antecedent`` (e.g. ``"FFF"``)."""
        key = [_LETTER_IN[ch] for ch in antecedent.upper()]
        hits = np.flatnonzero((self.antecedents == key).all(axis=1))
        if hits.size == 0:
            raise ValueError(f"no rule has the antecedent {antecedent!r}")
        return int(hits[0])


def _parse_one(i: int, rule) -> tuple[list[int], list[int]]:
    if isinstance(rule, str):
        left, sep, right = rule.replace(" ", "").upper().partition("->")
        if not sep or len(left) != 3 or len(right) != 2 or set(left) - set("NF") or set(right) - set("LH"):
            raise ValueError(f"rule {i}: {rule!r} is not of the form 'NFF -> LH'")
        return [_LETTER_IN[ch] for ch in left], [_LETTER_OUT[ch] for ch in right]
    if not isinstance(rule, Mapping) or set(rule) != {"if", "then"}:
        raise ValueError(
            f"rule {i}: expected a mapping with keys 'if' and 'then' or a string 'FFF -> HL', got {rule!r}"
        )
    ante, cons = [], []
    for names, terms, part, out in ((INPUTS, INPUT_TERMS, "if", ante), (OUTPUTS, OUTPUT_TERMS, "then", cons)):
        given = rule[part]
        if not isinstance(given, Mapping) or set(given) != set(names):
            raise ValueError(f"rule {i}: '{part}' must name exactly {list(names)}, got {given!r}")
        for name in names:
            term = str(given[name]).lower()
            if term not in terms:
                raise ValueError(f"rule {i}: {name} must be one of {list(terms)}, got {given[name]!r}")
            out.append(terms.index(term))
    return ante, cons


def parse_rules(spec: Iterable) -> RuleBase:
    """Build a :class:`RuleBase` from a list of rules in either documented form."""
    if isinstance(spec, RuleBase):
        return spec
    parsed = [_parse_one(i, rule) for i, rule in enumerate(spec)]
    if not parsed:
        raise ValueError("a rule base needs at least one rule")
    return RuleBase(np.array([a for a, _ in parsed]), np.array([c for _, c in parsed]))


#: Table 1 of the paper (rule 1, all Far, is the goal-seeking rule of the navigator).
PAPER_RULES = parse_rules(
    ["FFF -> HL", "NNN -> LH", "FNF -> LH", "FFN -> HL", "NFF -> LH", "NNF -> LH", "NFN -> HL", "FNN -> LH"]
)
