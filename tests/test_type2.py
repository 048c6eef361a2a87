"""Interval type-2 systems (fuzzy.type2) against PyIT2FLS, built the same in both; and against the type-1 engine."""

from __future__ import annotations

import numpy as np
import pytest

pyit2fls = pytest.importorskip("pyit2fls")

from fuzzy import PAPER_INITIAL, PAPER_TUNED, evaluate  # noqa: E402
from fuzzy.system import Variable  # noqa: E402
from fuzzy.type2 import MEMBERSHIPS, TYPE_REDUCTIONS, Type2System, it2sfls, it2sfls_theta  # noqa: E402


def _bell_centre_umf(x, p):  # PyIT2FLS has no bell of uncertain centre: its Gaussian one's form, on its bells
    g = pyit2fls.gbell_mf
    left, right = g(x, [p[0], p[1], p[2], 1.0]), g(x, [p[0], p[1], p[3], 1.0])
    return left * (x <= p[2]) + right * (x >= p[3]) + 1.0 * ((x > p[2]) & (x < p[3]))


def _bell_centre_lmf(x, p):
    g = pyit2fls.gbell_mf
    return np.minimum(g(x, [p[0], p[1], p[2], 1.0]), g(x, [p[0], p[1], p[3], 1.0]))


def _pyit2fls_set(membership, p, domain):
    """The PyIT2FLS set of a term with our parameters p."""
    P = pyit2fls
    if membership == "bell_width":
        a, b, c, f = p
        return P.IT2FS(domain, P.gbell_mf, [a * (1 + f), b, c, 1.0], P.gbell_mf, [a * (1 - f), b, c, 1.0])
    if membership == "bell_centre":
        a, b, c, f = p
        params = [a, b, c - f * a, c + f * a]
        return P.IT2FS(domain, _bell_centre_umf, params, _bell_centre_lmf, params)
    sigma, c, f = p
    if membership == "gauss_width":
        params = [c, sigma * (1 - f), sigma * (1 + f), 1.0]
        return P.IT2FS(domain, P.gauss_uncert_std_umf, params, P.gauss_uncert_std_lmf, params)
    params = [c - f * sigma, c + f * sigma, sigma, 1.0]
    return P.IT2FS(domain, P.gauss_uncert_mean_umf, params, P.gauss_uncert_mean_lmf, params)


def _random_system(rng, membership, kind, and_op, reduction):
    n_in = int(rng.integers(1, 4))
    inputs = [Variable(f"x{i}", 0.0, 10.0, tuple(f"t{k}" for k in range(int(rng.integers(2, 4))))) for i in range(n_in)]
    outputs = [Variable("y", -5.0, 5.0, ("low", "mid", "high")), Variable("z", 0.0, 1.0, ("low", "high"))]
    rules = []
    for _ in range(int(rng.integers(2, 9))):
        named = {v.name: str(rng.choice(v.terms)) for v in inputs if rng.random() < 0.8}
        then = {"y": float(rng.uniform(-5, 5)), "z": float(rng.uniform(0, 1))}
        if kind == "mamdani":
            then = {"y": str(rng.choice(outputs[0].terms)), "z": str(rng.choice(outputs[1].terms))}
        rules.append({"if": named, "then": then})
    system, constants = Type2System.from_rules(
        inputs, outputs, rules, kind=kind, membership=membership, and_op=and_op, type_reduction=reduction
    )
    lower, upper = system.bounds(fou=(0.0, 0.6))
    theta = rng.uniform(lower, upper)
    if kind == "sugeno":
        theta[system.n_input_params :] = constants.reshape(-1)
    return system, theta


def _pyit2fls_outputs(system, theta, x, algorithm):
    """The same system in PyIT2FLS (its IT2TSK: a rule's consequent the term's centre or the rule's constant)."""
    P = pyit2fls
    k = 4 if system.shape == "bell" else 3
    sets, at = [], 0
    for var in system.inputs:
        domain = np.linspace(var.low, var.high, 101)
        sets.append(
            [
                _pyit2fls_set(system.membership, theta[at + k * t : at + k * (t + 1)], domain)
                for t in range(len(var.terms))
            ]
        )
        at += k * len(var.terms)
    centres = [theta[at : at + len(system.outputs[0].terms)], theta[at + 3 : at + 5]]
    tsk = P.IT2TSK(P.product_t_norm if system.and_op == "product" else P.min_t_norm, P.max_s_norm)
    for var in system.inputs:
        tsk.add_input_variable(var.name)
    for var in system.outputs:
        tsk.add_output_variable(var.name)
    zero = {v.name: 0.0 for v in system.inputs}
    for r in range(system.n_rules):
        antecedent = [
            (var.name, sets[v][t]) for v, (var, t) in enumerate(zip(system.inputs, system.antecedents[r])) if t >= 0
        ]
        if system.kind == "sugeno":
            constant = theta[system.n_input_params + 2 * r : system.n_input_params + 2 * r + 2]
        else:
            constant = [centres[o][system.consequents[r, o]] for o in range(2)]
        tsk.add_rule(antecedent, [("y", {"const": constant[0], **zero}), ("z", {"const": constant[1], **zero})])
    tsk.algorithm = algorithm
    rows = [tsk.evaluate({v.name: row[i] for i, v in enumerate(system.inputs)}) for row in x]
    return np.array([[row["y"], row["z"]] for row in rows])


def _nie_tan_pair(intervals, params=()):
    value = pyit2fls.NT_algorithm(intervals, params)
    return value, value  # IT2TSK crisps a pair


@pytest.mark.parametrize("membership", MEMBERSHIPS)
@pytest.mark.parametrize("reduction", TYPE_REDUCTIONS)
def test_random_systems_agree_with_pyit2fls(membership, reduction):
    rng = np.random.default_rng(MEMBERSHIPS.index(membership) * 10 + TYPE_REDUCTIONS.index(reduction))
    # not PyIT2FLS 0.9's EKM_algorithm: on some of these systems it loops for ever, on others it stops off
    # the end points that KM_algorithm and an exhaustive search over the weights agree on
    references = [pyit2fls.KM_algorithm] if reduction == "karnik_mendel" else [_nie_tan_pair]
    spread = []
    for trial in range(6):
        kind, and_op = ("mamdani", "sugeno")[trial % 2], ("min", "product")[trial // 2 % 2]
        system, theta = _random_system(rng, membership, kind, and_op, reduction)
        x = rng.uniform(0.0, 10.0, (40, len(system.inputs)))
        ours = system(theta, x)
        for algorithm in references:
            np.testing.assert_allclose(ours, _pyit2fls_outputs(system, theta, x, algorithm), atol=1e-6, rtol=0)
        spread.append(np.ptp(ours, axis=0).max())
    assert np.median(spread) > 0.01  # the inputs move the outputs


@pytest.mark.parametrize("theta", [PAPER_INITIAL, PAPER_TUNED], ids=["initial", "published"])
@pytest.mark.parametrize("reduction", TYPE_REDUCTIONS)
def test_with_no_footprint_the_it2sfls_is_the_t1sfls(theta, reduction):
    x = np.random.default_rng(0).uniform(0.0, 200.0, (500, 3))
    system = it2sfls(type_reduction=reduction)
    t1 = evaluate(theta, x)
    np.testing.assert_allclose(system(it2sfls_theta(theta, 0.0), x), t1, atol=1e-12, rtol=0)
    assert np.abs(system(it2sfls_theta(theta, 0.3), x) - t1).max() > 0.1  # a footprint changes the controller


def test_a_population_is_inferred_at_once_as_one_by_one():
    system = it2sfls()
    rng = np.random.default_rng(1)
    thetas = it2sfls_theta(np.tile(PAPER_INITIAL, (4, 1)), rng.uniform(0.0, 0.8, (4, 6)))
    x = rng.uniform(20.0, 150.0, (4, 30, 3))
    together = system(thetas, x)
    for p in range(4):
        np.testing.assert_array_equal(together[p], system(thetas[p], x[p]))


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda t: t.__setitem__(3, 1.0), "d_f.near.fou"),
        (lambda t: t.__setitem__(0, -1.0), "d_f.near.a must be > 0"),
        (lambda t: t.__setitem__(5, np.nan), "non-finite value at d_f.far.b"),
    ],
)
def test_bad_parameters_are_named(change, message):
    theta = it2sfls_theta(PAPER_INITIAL, 0.2)
    change(theta)
    with pytest.raises(ValueError, match=message):
        it2sfls()(theta, np.full((1, 3), 50.0))


def test_bad_settings_and_inputs_are_refused():
    with pytest.raises(ValueError, match="type_reduction must be one of"):
        it2sfls(type_reduction="wekm")
    with pytest.raises(ValueError, match="non-finite d_l"):
        it2sfls()(it2sfls_theta(PAPER_INITIAL, 0.2), np.array([[50.0, np.inf, 50.0]]))


def test_the_karnik_mendel_end_points_are_the_extremes_over_every_choice_of_weights():
    import itertools

    from fuzzy import _type2

    rng = np.random.default_rng(2)
    for _ in range(300):
        n = int(rng.integers(1, 7))
        y = rng.choice([-2.0, 0.5, 3.0, rng.uniform(-5, 5)], n)  # ties, as rules sharing a term give
        lower = rng.uniform(0, 1, n) * (rng.random(n) < 0.7)
        upper = lower + rng.uniform(0, 1, n) * (rng.random(n) < 0.9)
        if not upper.sum() > 0:
            continue
        averages = [
            (w * y).sum() / w.sum()
            for w in (np.where(np.array(m, bool), upper, lower) for m in itertools.product([0, 1], repeat=n))
            if w.sum() > 0
        ]
        y_l, y_r = _type2.karnik_mendel(y.copy(), lower.copy(), upper.copy(), n)
        assert y_l == pytest.approx(min(averages), abs=1e-12) and y_r == pytest.approx(max(averages), abs=1e-12)
