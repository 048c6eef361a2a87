"""The general fuzzy system: the T1-SFLS as an instance of it, skfuzzy agreement, Sugeno, layout, errors."""

import numpy as np
import pytest

from fuzzy import LOWER, PAPER_INITIAL, PAPER_TUNED, PARAM_NAMES, UPPER, evaluate
from fuzzy.system import FuzzySystem, Variable, from_rules, t1sfls
from fuzzy.twin import system_twin


def _thetas(rng, n):
    return np.vstack([PAPER_INITIAL, PAPER_TUNED, rng.uniform(LOWER, UPPER, (n, 30))])


@pytest.mark.parametrize("and_op", ["min", "product"])
def test_t1sfls_instance_gives_the_same_bits_as_the_paper_kernels(rng, and_op):
    thetas = _thetas(rng, 30)
    x = rng.uniform(0.0, 170.0, (400, 3))  # inside and outside the input range
    assert np.array_equal(t1sfls(and_op=and_op)(thetas, x), evaluate(thetas, x, and_op=and_op))
    per = rng.uniform(0.0, 170.0, (thetas.shape[0], 50, 3))  # one batch per candidate
    assert np.array_equal(t1sfls(and_op=and_op)(thetas, per), evaluate(thetas, per, and_op=and_op))


@pytest.mark.parametrize("and_op", ["min", "product"])
@pytest.mark.slow
def test_t1sfls_instance_centroid_equals_the_prefix_sum_centroid(rng, and_op):
    thetas = _thetas(rng, 10)
    x = rng.uniform(20.0, 150.0, (300, 3))
    ours = t1sfls(defuzz="centroid", and_op=and_op)(thetas, x)
    assert np.abs(ours - evaluate(thetas, x, defuzz="centroid", and_op=and_op)).max() < 1e-9


def test_t1sfls_layout_is_the_papers():
    system = t1sfls()
    assert system.names() == PARAM_NAMES
    lower, upper = system.bounds()
    assert lower.shape == upper.shape == (30,) and (lower < upper).all()


def _four_input_system():
    three = ("low", "mid", "high")
    inputs = [Variable("a", 0.0, 10.0, three), Variable("b", -1.0, 1.0, ("neg", "pos")), Variable("c", 5, 9, three)]
    inputs.append(Variable("d", 0.0, 1.0, ("small", "big")))
    outputs = [Variable("u", -2.0, 2.0, three), Variable("v", 0.0, 5.0, ("slow", "fast"))]
    rules = [
        {"if": {"a": "low", "b": "neg"}, "then": {"u": "low", "v": "slow"}},
        {"if": {"a": "mid", "c": "high", "d": "big"}, "then": {"u": "mid", "v": "fast"}},
        {"if": {"a": "high"}, "then": {"u": "high", "v": "slow"}},
        {"if": {"b": "pos", "c": "low"}, "then": {"u": "mid", "v": "fast"}},
        {"if": {"c": "mid", "d": "small"}, "then": {"u": "low", "v": "fast"}},
    ]
    return inputs, outputs, rules


@pytest.mark.slow
@pytest.mark.parametrize("and_op", ["min", "product"])
def test_general_mamdani_centroid_agrees_with_skfuzzy_on_its_input_grid(rng, and_op):
    inputs, outputs, rules = _four_input_system()
    system, _ = from_rules(inputs, outputs, rules, defuzz="centroid", and_op=and_op)
    lower, upper = system.bounds(width=(0.1, 0.6))
    worst = 0.0
    for _ in range(6):
        theta = rng.uniform(lower, upper)
        grid = np.stack([rng.integers(0, 131, 300) / 130 * (v.high - v.low) + v.low for v in inputs], axis=1)
        ours = system(theta, grid)
        worst = max(worst, np.abs(ours - system_twin(system, theta)(grid)).max())
    assert worst <= 1e-5, worst


def test_sugeno_is_the_firing_weighted_mean_of_the_rule_constants(rng):
    inputs, outputs, rules = _four_input_system()
    sugeno_rules = [{"if": r["if"], "then": {"u": 0.1 * i, "v": 1.0 + i}} for i, r in enumerate(rules)]
    system, constants = from_rules(inputs, outputs, sugeno_rules, kind="sugeno", and_op="product")
    lower, upper = system.bounds()
    theta = rng.uniform(lower, upper)
    theta[system.n_input_params :] = constants.reshape(-1)
    assert system.names()[-2:] == ("rule4.u", "rule4.v")
    x = np.stack([rng.uniform(v.low - 1, v.high + 1, 200) for v in inputs], axis=1)
    tables = system.tables(theta)
    expected = np.empty((200, 2))
    for n in range(200):
        w = []
        for ante in system.antecedents:
            s = 1.0
            for i, t in enumerate(ante):
                if t >= 0:
                    xi = np.clip(x[n, i], inputs[i].low, inputs[i].high)
                    a, b, c = tables.in_params[0, i, t]
                    s *= 1.0 / (1.0 + abs((xi - c) / a) ** (2 * b))
            w.append(s)
        expected[n] = np.asarray(w) @ constants / np.sum(w)
    assert np.allclose(system(theta, x), expected, rtol=1e-12, atol=1e-12)


def test_no_rule_fires_gives_the_middle_of_each_output():
    system, _ = from_rules(
        [Variable("x", 0.0, 1.0, ("lo",))], [Variable("y", 2.0, 4.0, ("a",))], [{"if": {"x": "lo"}, "then": {"y": "a"}}]
    )
    theta = np.array([1e-3, 50.0, 0.0, 1.0, 1.0, 3.0])  # a needle at 0; x = 1 is far from it: grade 0 in floats
    assert system(theta, [[1.0]])[0, 0] == 3.0


@pytest.mark.parametrize(
    "theta, x, match",
    [
        (np.full(30, np.nan), [[50, 50, 50]], "non-finite value at d_f.near.a"),
        (PAPER_TUNED, [[50, np.inf, 50]], "non-finite d_l"),
        (PAPER_TUNED[:29], [[50, 50, 50]], r"shape \(30,\)"),
        (PAPER_TUNED, [[50, 50]], r"shape \(N, 3\)"),
        (-PAPER_TUNED, [[50, 50, 50]], "a > 0 and b > 0"),
    ],
)
def test_bad_parameters_or_inputs_raise_a_clear_error(theta, x, match):
    with pytest.raises(ValueError, match=match):
        t1sfls()(theta, x)


def test_bad_structures_raise_a_clear_error():
    x = Variable("x", 0.0, 1.0, ("lo", "hi"))
    y = Variable("y", 0.0, 1.0, ("lo", "hi"))
    with pytest.raises(ValueError, match="no input term x='mid'"):
        from_rules([x], [y], [{"if": {"x": "mid"}, "then": {"y": "lo"}}])
    with pytest.raises(ValueError, match="finite range"):
        Variable("z", 1.0, 1.0, ("a",))
    with pytest.raises(ValueError, match="Sugeno system defuzzifies"):
        FuzzySystem((x,), (y,), [[0]], [[0]], kind="sugeno", defuzz="centroid")
