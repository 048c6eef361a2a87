"""MATLAB Fuzzy Logic Toolbox ``.fis`` export and import.

The text format (``[System]``, ``[Input1..3]``, ``[Output1..2]``, ``[Rules]``)
as ``writeFIS`` writes it; membership functions are ``gbellmf`` with MATLAB's
parameter order ``[a b c]`` (the same as ours).  A rule line reads
``i1 i2 i3, o1 o2 (weight) : connection`` with 1-based term indices and
connection 1 = AND.  Floats are written in their shortest round-trip form, so
export then import returns the same numbers bit for bit.

MATLAB's Mamdani systems defuzzify by ``centroid`` (and bisector, mom, ...);
the paper's equation 8 (weighted average) is written as ``wtaver``, which
MATLAB accepts only for Sugeno systems: export with ``defuzz="centroid"`` for
use in MATLAB.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass

import numpy as np

from .params import INPUT_RANGE_CM, INPUT_TERMS, INPUTS, OUTPUT_RANGE_CM_S, OUTPUT_TERMS, OUTPUTS, validate_theta
from .rules import PAPER_RULES, RuleBase, parse_rules

_DEFUZZ_TO_FIS = {"centroid": "centroid", "weighted_average": "wtaver"}
_AND_TO_FIS = {"min": "min", "product": "prod"}


@dataclass(frozen=True)
class FisController:
    """What a ``.fis`` file holds: parameters (30,), rules and the operators."""

    theta: np.ndarray
    rules: RuleBase
    and_op: str
    defuzz: str
    name: str


def _num(value: float) -> str:
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def export_fis(
    theta, path: str | os.PathLike | None = None, *, rules=PAPER_RULES, and_op="min", defuzz="centroid", name="t1sfls"
) -> str:
    """The controller as ``.fis`` text; also written to ``path`` if given."""
    params = validate_theta(theta)[0].reshape(5, 2, 3)
    rules = parse_rules(rules)
    if and_op not in _AND_TO_FIS or defuzz not in _DEFUZZ_TO_FIS:
        raise ValueError(f"unsupported and_op {and_op!r} or defuzz {defuzz!r}")
    lines = [
        "[System]",
        f"Name='{name}'",
        "Type='mamdani'",
        "Version=2.0",
        "NumInputs=3",
        "NumOutputs=2",
        f"NumRules={len(rules)}",
        f"AndMethod='{_AND_TO_FIS[and_op]}'",
        "OrMethod='max'",
        "ImpMethod='min'",
        "AggMethod='max'",
        f"DefuzzMethod='{_DEFUZZ_TO_FIS[defuzz]}'",
        "",
    ]
    for i, var in enumerate(INPUTS + OUTPUTS):
        is_input = var in INPUTS
        section = f"Input{i + 1}" if is_input else f"Output{i - 2}"
        lo, hi = INPUT_RANGE_CM if is_input else OUTPUT_RANGE_CM_S
        lines += [f"[{section}]", f"Name='{var}'", f"Range=[{_num(lo)} {_num(hi)}]", "NumMFs=2"]
        for t, term in enumerate(INPUT_TERMS if is_input else OUTPUT_TERMS):
            abc = " ".join(_num(v) for v in params[i, t])
            lines.append(f"MF{t + 1}='{term.capitalize()}':'gbellmf',[{abc}]")
        lines.append("")
    return _with_rules(lines, rules.antecedents, rules.consequents, path)


def _with_rules(lines: list[str], antecedents, consequents, path) -> str:
    """The ``.fis`` text: ``lines`` then the ``[Rules]`` section (1-based terms, weight 1, AND), written to
    ``path`` when it is given."""
    lines.append("[Rules]")
    for ante, cons in zip(antecedents, consequents):
        lines.append(" ".join(str(t + 1) for t in ante) + ", " + " ".join(str(t + 1) for t in cons) + " (1) : 1")
    text = "\n".join(lines) + "\n"
    if path is not None:
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
    return text


def _sections(text: str) -> dict[str, dict[str, str] | list[str]]:
    sections: dict = {}
    current = None
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("%"):
            continue
        header = re.fullmatch(r"\[(\w+)\]", line)
        if header:
            current = header.group(1)
            sections[current] = [] if current == "Rules" else {}
        elif current is None:
            raise ValueError(f"line outside any section: {raw!r}")
        elif current == "Rules":
            sections[current].append(line)
        else:
            key, sep, value = line.partition("=")
            if not sep:
                raise ValueError(f"[{current}]: expected key=value, got {raw!r}")
            sections[current][key.strip()] = value.strip()
    return sections


def import_fis(source: str | os.PathLike) -> FisController:
    """Read a ``.fis`` file (path) or text of the T1-SFLS shape (3 inputs,
    2 outputs, two gbellmf terms each, AND rules over all inputs)."""
    text = source
    if isinstance(source, os.PathLike) or (isinstance(source, str) and "\n" not in source):
        with open(source, encoding="utf-8") as fh:
            text = fh.read()
    sec = _sections(text)
    system = sec.get("System")
    if not isinstance(system, dict):
        raise ValueError(".fis text has no [System] section")
    if system.get("NumInputs") != "3" or system.get("NumOutputs") != "2":
        raise ValueError("a T1-SFLS .fis needs NumInputs=3 and NumOutputs=2")
    unquote = lambda s: s.strip().strip("'")  # noqa: E731
    and_op = {v: k for k, v in _AND_TO_FIS.items()}.get(unquote(system.get("AndMethod", "'min'")))
    defuzz = {v: k for k, v in _DEFUZZ_TO_FIS.items()}.get(unquote(system.get("DefuzzMethod", "'centroid'")))
    if and_op is None or defuzz is None:
        raise ValueError(
            f"unsupported AndMethod {system.get('AndMethod')} or DefuzzMethod {system.get('DefuzzMethod')}"
        )
    theta = np.empty(30)
    for i, var in enumerate(INPUTS + OUTPUTS):
        section = f"Input{i + 1}" if var in INPUTS else f"Output{i - 2}"
        body = sec.get(section)
        if not isinstance(body, dict):
            raise ValueError(f".fis text has no [{section}] section")
        if unquote(body.get("Name", "")) != var or body.get("NumMFs") != "2":
            raise ValueError(f"[{section}] must be Name='{var}' with NumMFs=2")
        for t in range(2):
            mf = re.fullmatch(r"'([^']*)'\s*:\s*'(\w+)'\s*,\s*\[([^\]]*)\]", body.get(f"MF{t + 1}", ""))
            if not mf or mf.group(2) != "gbellmf":
                raise ValueError(f"[{section}] MF{t + 1} must be a gbellmf, got {body.get(f'MF{t + 1}')!r}")
            values = [float(v) for v in mf.group(3).replace(",", " ").split()]
            if len(values) != 3:
                raise ValueError(f"[{section}] MF{t + 1} needs three parameters [a b c]")
            theta[6 * i + 3 * t : 6 * i + 3 * t + 3] = values
    rules = []
    for line in sec.get("Rules", []):
        m = re.fullmatch(r"(\d+)\s+(\d+)\s+(\d+)\s*,\s*(\d+)\s+(\d+)\s*\(([^)]*)\)\s*:\s*(\d+)", line)
        if not m:
            raise ValueError(f"[Rules]: cannot read {line!r} (expected 'i1 i2 i3, o1 o2 (w) : 1', terms 1 or 2)")
        idx = [int(g) for g in m.groups()[:5]]
        if any(v not in (1, 2) for v in idx) or float(m.group(6)) != 1.0 or m.group(7) != "1":
            raise ValueError(f"[Rules]: {line!r} needs terms 1 or 2, weight 1 and AND (connection 1)")
        rules.append("".join("NF"[v - 1] for v in idx[:3]) + "->" + "".join("LH"[v - 1] for v in idx[3:]))
    return FisController(
        theta=validate_theta(theta)[0],
        rules=parse_rules(rules),
        and_op=and_op,
        defuzz=defuzz,
        name=unquote(system.get("Name", "''")),
    )


def export_system_fis(system, theta, path: str | os.PathLike | None = None, *, name: str = "system") -> str:
    """A :class:`fuzzy.system.FuzzySystem` with one parameter vector as ``.fis`` text (also written to ``path``):
    Mamdani with ``gbellmf`` terms, or Sugeno with one ``constant`` output MF per rule and output.  Rule
    lines give 0 for an input a rule does not name, as MATLAB does."""
    tables = system.tables(theta)
    vector = tables.theta[0]
    sugeno = system.kind == "sugeno"
    defuzz = "wtaver" if sugeno else _DEFUZZ_TO_FIS[system.defuzz]
    lines = [
        "[System]",
        f"Name='{name}'",
        f"Type='{system.kind}'",
        "Version=2.0",
        f"NumInputs={len(system.inputs)}",
        f"NumOutputs={len(system.outputs)}",
        f"NumRules={system.n_rules}",
        f"AndMethod='{_AND_TO_FIS[system.and_op]}'",
        "OrMethod='max'",
        f"ImpMethod='{'prod' if sugeno else 'min'}'",
        f"AggMethod='{'sum' if sugeno else 'max'}'",
        f"DefuzzMethod='{defuzz}'",
        "",
    ]
    at = 0
    for i, var in enumerate(system.inputs):
        lines += [f"[Input{i + 1}]", f"Name='{var.name}'", f"Range=[{_num(var.low)} {_num(var.high)}]"]
        lines.append(f"NumMFs={len(var.terms)}")
        for t, term in enumerate(var.terms):
            lines.append(f"MF{t + 1}='{term}':'gbellmf',[{' '.join(_num(v) for v in vector[at : at + 3])}]")
            at += 3
        lines.append("")
    for o, var in enumerate(system.outputs):
        lines += [f"[Output{o + 1}]", f"Name='{var.name}'", f"Range=[{_num(var.low)} {_num(var.high)}]"]
        if sugeno:
            lines.append(f"NumMFs={system.n_rules}")
            for r in range(system.n_rules):
                lines.append(f"MF{r + 1}='rule{r}':'constant',[{_num(tables.centres[0, o, r])}]")
        else:
            lines.append(f"NumMFs={len(var.terms)}")
            for t, term in enumerate(var.terms):
                lines.append(f"MF{t + 1}='{term}':'gbellmf',[{' '.join(_num(v) for v in vector[at : at + 3])}]")
                at += 3
        lines.append("")
    return _with_rules(lines, system.antecedents, system.consequents, path)
