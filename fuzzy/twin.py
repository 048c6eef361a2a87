"""The same controller built with ``skfuzzy.control``, for cross-checks.

scikit-fuzzy samples every universe: inputs 20..150 cm at ``input_step_cm``
and outputs 6.7..16.7 cm/s at ``resolution`` points.  Antecedent grades are
linearly interpolated between input samples, so agreement with
:func:`fuzzy.evaluate` (centroid mode, same ``resolution``) is to rounding on
the input grid and to the interpolation error elsewhere.
"""

from __future__ import annotations

import numpy as np

from .engine import output_universe
from .params import INPUT_RANGE_CM, INPUT_TERMS, INPUTS, OUTPUT_TERMS, OUTPUTS, validate_theta
from .rules import PAPER_RULES, parse_rules


class SkfuzzyTwin:
    """A ``skfuzzy.control`` system equal to one T1-SFLS controller (centroid mode).

    Attributes
    ----------
    system : skfuzzy.control.ControlSystem
    simulation : skfuzzy.control.ControlSystemSimulation
    """

    def __init__(self, theta, *, rules=PAPER_RULES, and_op="min", input_step_cm=1.0, resolution=1001):
        import skfuzzy as fuzz
        from skfuzzy import control as ctrl

        batch = validate_theta(theta)
        if batch.shape[0] != 1:
            raise ValueError("skfuzzy_twin takes one parameter vector of shape (30,)")
        if and_op not in ("min", "product"):
            raise ValueError(f"and_op must be 'min' or 'product', got {and_op!r}")
        params = batch[0].reshape(5, 2, 3)
        lo, hi = INPUT_RANGE_CM
        in_universe = np.linspace(lo, hi, int(round((hi - lo) / input_step_cm)) + 1)
        out_universe = output_universe(resolution)
        variables = []
        for i, name in enumerate(INPUTS + OUTPUTS):
            if name in INPUTS:
                var, terms = ctrl.Antecedent(in_universe, name), INPUT_TERMS
            else:
                var, terms = ctrl.Consequent(out_universe, name, defuzzify_method="centroid"), OUTPUT_TERMS
            for t, term in enumerate(terms):
                a, b, c = params[i, t]
                var[term] = fuzz.gbellmf(var.universe, a, b, c)
            variables.append(var)
        and_func = np.fmin if and_op == "min" else np.multiply
        skrules = []
        for ante, cons in zip(parse_rules(rules).antecedents, parse_rules(rules).consequents):
            d_f, d_l, d_r = (variables[v][INPUT_TERMS[t]] for v, t in enumerate(ante))
            outputs = tuple(variables[3 + o][OUTPUT_TERMS[t]] for o, t in enumerate(cons))
            skrules.append(ctrl.Rule(d_f & d_l & d_r, outputs, and_func=and_func))
        self.system = ctrl.ControlSystem(skrules)
        # no result cache: every compute() really computes (benchmarks rely on it)
        self.simulation = ctrl.ControlSystemSimulation(self.system, cache=False)

    def compute_one(self, d_f: float, d_l: float, d_r: float) -> tuple[float, float]:
        """One ``compute()``: wheel speeds (m_r, m_l) in cm/s for one input in cm."""
        sim = self.simulation
        sim.input["d_f"], sim.input["d_l"], sim.input["d_r"] = d_f, d_l, d_r
        sim.compute()
        return float(sim.output["m_r"]), float(sim.output["m_l"])

    def __call__(self, x, *, one_at_a_time: bool = False) -> np.ndarray:
        """Evaluate inputs (N, 3) in cm; returns (N, 2) in cm/s.

        By default one ``compute()`` over array inputs (skfuzzy's batched
        mode, the same arithmetic per element); ``one_at_a_time`` loops.
        """
        x = np.clip(np.asarray(x, float).reshape(-1, 3), *INPUT_RANGE_CM)
        if one_at_a_time:
            return np.array([self.compute_one(*row) for row in x])
        from skfuzzy import control as ctrl

        sim = ctrl.ControlSystemSimulation(self.system, cache=False)  # fresh: skfuzzy resets on a change of mode
        sim.input["d_f"], sim.input["d_l"], sim.input["d_r"] = x[:, 0].copy(), x[:, 1].copy(), x[:, 2].copy()
        sim.compute()
        return np.stack([np.asarray(sim.output["m_r"], float), np.asarray(sim.output["m_l"], float)], axis=-1)


def skfuzzy_twin(theta, *, rules=PAPER_RULES, and_op="min", input_step_cm=1.0, resolution=1001) -> SkfuzzyTwin:
    """Build the ``skfuzzy.control`` twin of controller ``theta`` (30,)."""
    return SkfuzzyTwin(theta, rules=rules, and_op=and_op, input_step_cm=input_step_cm, resolution=resolution)


def system_twin(system, theta, *, input_points: int = 131):
    """The ``skfuzzy.control`` twin of a Mamdani centroid :class:`fuzzy.system.FuzzySystem` with one
    parameter vector ``theta``: a function of inputs (N, I) -> outputs (N, O).  Inputs are sampled at
    ``input_points`` per variable (agreement is to rounding on that grid); rules naming no input term
    are not supported by skfuzzy and raise."""
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    if system.kind != "mamdani" or system.defuzz != "centroid":
        raise ValueError("skfuzzy's twin is for Mamdani systems with centroid defuzzification")
    tables = system.tables(theta)
    ins = [ctrl.Antecedent(np.linspace(v.low, v.high, input_points), v.name) for v in system.inputs]
    outs = [ctrl.Consequent(u, v.name, defuzzify_method="centroid") for u, v in zip(tables.universes, system.outputs)]
    for i, (var, spec) in enumerate(zip(ins, system.inputs)):
        for t, term in enumerate(spec.terms):
            var[term] = fuzz.gbellmf(var.universe, *tables.in_params[0, i, t])
    for o, (var, spec) in enumerate(zip(outs, system.outputs)):
        for t, term in enumerate(spec.terms):
            var[term] = tables.out_mf[0, o, t]
    and_func = np.fmin if system.and_op == "min" else np.multiply
    rules = []
    for ante, cons in zip(system.antecedents, system.consequents):
        named = [ins[i][system.inputs[i].terms[t]] for i, t in enumerate(ante) if t >= 0]
        if not named:
            raise ValueError("skfuzzy needs every rule to name an input term")
        antecedent = named[0]
        for term in named[1:]:
            antecedent = antecedent & term
        consequent = tuple(outs[o][system.outputs[o].terms[t]] for o, t in enumerate(cons))
        rules.append(ctrl.Rule(antecedent, consequent, and_func=and_func))
    control = ctrl.ControlSystem(rules)

    def evaluate(x):
        x = np.asarray(x, dtype=np.float64)
        sim = ctrl.ControlSystemSimulation(control, cache=False)
        for i, v in enumerate(system.inputs):
            sim.input[v.name] = np.clip(x[:, i], v.low, v.high).copy()
        sim.compute()
        return np.stack([np.asarray(sim.output[v.name], float) for v in system.outputs], axis=-1)

    return evaluate
