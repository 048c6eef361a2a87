"""The inference engine: fast path against the NumPy path, both against
independent computations (a plain rule loop, scikit-fuzzy, a 100k-point centroid)."""

import itertools

import numpy as np
import pytest
import skfuzzy
from conftest import random_thetas

from fuzzy import (
    PAPER_INITIAL,
    PAPER_RULES,
    PAPER_TUNED,
    compile_controller,
    evaluate,
    gbell,
    output_universe,
    skfuzzy_twin,
)
from fuzzy.engine import OUTPUT_MID_CM_S


def test_gbell_equals_skfuzzy(rng):
    x = rng.uniform(-50, 200, 500)
    for a, b, c in [(65, 2.5, 20), (3.61, 2.601, 6.515), (0.5, 7.0, 100)]:
        assert np.array_equal(gbell(x, a, b, c), skfuzzy.gbellmf(x, a, b, c))
    grid = gbell(x[:, None], np.array([1.0, 2.0]), 2.0, 0.0)
    assert grid.shape == (500, 2)


def plain_weighted_average(theta, x, and_op="min"):
    """Equation 8 written as a Python loop over the rules, one input at a time."""
    p = np.asarray(theta).reshape(5, 2, 3)
    out = np.empty((len(x), 2))
    for n, inputs in enumerate(x):
        inputs = np.clip(inputs, 20, 150)
        num = [0.0, 0.0]
        den = 0.0
        for ante, cons in zip(PAPER_RULES.antecedents, PAPER_RULES.consequents):
            grades = [
                1.0 / (1.0 + abs((inputs[v] - p[v, t, 2]) / p[v, t, 0]) ** (2 * p[v, t, 1])) for v, t in enumerate(ante)
            ]
            w = min(grades) if and_op == "min" else grades[0] * grades[1] * grades[2]
            for o in range(2):
                num[o] += w * p[3 + o, cons[o], 2]
            den += w
        out[n] = [num[0] / den, num[1] / den] if den > 0 else [OUTPUT_MID_CM_S] * 2
    return out


@pytest.mark.parametrize("and_op", ["min", "product"])
def test_weighted_average_equals_a_plain_rule_loop(rng, and_op):
    x = rng.uniform(0, 170, (400, 3))  # some inputs outside 20..150: clipped
    for theta in [PAPER_INITIAL, PAPER_TUNED, *random_thetas(rng, 5)]:
        want = plain_weighted_average(theta, x, and_op)
        for backend in ("numba", "numpy"):
            got = evaluate(theta, x, and_op=and_op, backend=backend)
            assert np.abs(got - want).max() <= 1e-12


@pytest.mark.parametrize(
    "defuzz, and_op", list(itertools.product(["weighted_average", "centroid"], ["min", "product"]))
)
@pytest.mark.slow
def test_numba_path_equals_numpy_path(rng, defuzz, and_op):
    thetas = np.vstack([PAPER_INITIAL, PAPER_TUNED, random_thetas(rng, 6)])
    x = np.vstack([rng.uniform(20, 150, (300, 3)), rng.integers(20, 151, (100, 3)), [[20, 20, 20], [150, 150, 150]]])
    for resolution in (1001, 37):
        ctrl = compile_controller(thetas, defuzz=defuzz, and_op=and_op, resolution=resolution)
        fast, slow = ctrl(x), ctrl(x, backend="numpy")
        assert fast.shape == (8, 402, 2)
        assert np.abs(fast - slow).max() <= 1e-12
    # per-candidate inputs (P, N, 3) too
    xp = rng.uniform(20, 150, (8, 50, 3))
    ctrl = compile_controller(thetas, defuzz=defuzz, and_op=and_op)
    assert np.abs(ctrl(xp) - ctrl(xp, backend="numpy")).max() <= 1e-12


def test_shapes_and_broadcasting(rng):
    x = rng.uniform(20, 150, (7, 3))
    assert evaluate(PAPER_INITIAL, x).shape == (7, 2)
    both = evaluate(np.stack([PAPER_INITIAL, PAPER_TUNED]), x)
    assert both.shape == (2, 7, 2)
    assert np.array_equal(both[1], evaluate(PAPER_TUNED, x))
    shared_theta = evaluate(PAPER_TUNED, np.stack([x, x[::-1]]))
    assert shared_theta.shape == (2, 7, 2) and np.array_equal(shared_theta[1], evaluate(PAPER_TUNED, x[::-1]))


@pytest.mark.slow
def test_evaluate_one_equals_the_batch(rng):
    for defuzz in ("weighted_average", "centroid"):
        ctrl = compile_controller(PAPER_TUNED, defuzz=defuzz)
        for x in rng.uniform(0, 170, (20, 3)):
            assert np.allclose(ctrl.evaluate_one(*x), ctrl(x[None])[0], rtol=0, atol=1e-12)


@pytest.mark.slow
def test_agrees_with_skfuzzy_control_on_the_input_grid(rng):
    """Centroid mode against skfuzzy.control: same universes (inputs at 1 cm,
    outputs at 1001 points), inputs on the input grid, 1000 inputs each, for the presets and 8 random thetas."""
    thetas = [PAPER_INITIAL, PAPER_TUNED, *random_thetas(rng, 8)]
    x = rng.integers(20, 151, (1000, 3)).astype(float)
    worst = 0.0
    for theta in thetas:
        ours = evaluate(theta, x, defuzz="centroid", resolution=1001)
        theirs = skfuzzy_twin(theta, input_step_cm=1.0, resolution=1001)(x)
        worst = max(worst, np.abs(ours - theirs).max())
    assert worst <= 1e-5, worst
    print(f"max |ours - skfuzzy| over {len(thetas)} thetas x 1000 inputs: {worst:.2e}")


def test_skfuzzy_twin_one_at_a_time_equals_batched(rng):
    x = rng.integers(20, 151, (30, 3)).astype(float)
    twin = skfuzzy_twin(PAPER_TUNED)
    assert np.array_equal(twin(x), twin(x, one_at_a_time=True))


def dense_centroid(theta, x, points=100_000, and_op="min"):
    """An independent centroid: memberships at the real inputs, the aggregated
    set sampled at ``points`` points and integrated with numpy.trapezoid."""
    p = np.asarray(theta).reshape(5, 2, 3)
    mu = gbell(x[:, :, None], p[None, :3, :, 0], p[None, :3, :, 1], p[None, :3, :, 2])  # (N, 3, 2)
    picked = mu[:, np.arange(3), PAPER_RULES.antecedents]  # (N, R, 3)
    w = picked.min(-1) if and_op == "min" else picked.prod(-1)
    y = np.linspace(6.7, 16.7, points)
    out = np.empty((len(x), 2))
    for o in range(2):
        cuts = np.stack([np.where(PAPER_RULES.consequents[:, o] == t, w, 0).max(-1) for t in (0, 1)], -1)
        terms = gbell(y, p[3 + o, :, 0, None], p[3 + o, :, 1, None], p[3 + o, :, 2, None])  # (2, K)
        for start in range(0, len(x), 100):
            agg = np.minimum(terms[None], cuts[start : start + 100, :, None]).max(1)
            out[start : start + 100, o] = np.trapezoid(agg * y, y, axis=-1) / np.trapezoid(agg, y, axis=-1)
    return out


@pytest.mark.slow
def test_agrees_with_a_100k_point_centroid_at_real_inputs(rng):
    """Off the input grid (where skfuzzy interpolates its sampled inputs): the
    engine on a 100,000-point universe against an independent 100,000-point
    centroid, for the presets and 8 random thetas, 1000 real inputs each."""
    x = rng.uniform(20, 150, (1000, 3))
    worst = 0.0
    for theta in [PAPER_INITIAL, PAPER_TUNED, *random_thetas(rng, 8)]:
        ours = evaluate(theta, x, defuzz="centroid", resolution=100_000)
        worst = max(worst, np.abs(ours - dense_centroid(theta, x)).max())
    assert worst <= 1e-5, worst


@pytest.mark.slow
def test_default_resolution_is_within_1e5_of_the_dense_centroid_for_the_presets(rng):
    """The default 1001-point universe against the 100k-point centroid.  For
    the presets it is within 1e-5; for random thetas with narrow output sets
    the discretization error reaches ~1.1e-5 (measured; it falls as 1 / K**2)."""
    x = rng.uniform(20, 150, (1000, 3))
    for theta in [PAPER_INITIAL, PAPER_TUNED]:
        assert np.abs(evaluate(theta, x, defuzz="centroid") - dense_centroid(theta, x)).max() <= 1e-5


def test_output_finite_and_in_range_for_thetas_inside_the_bounds(rng):
    thetas = np.vstack([random_thetas(rng, 200), LOWER_UPPER_CORNERS])
    x = np.vstack([rng.uniform(-1e3, 1e3, (200, 3)), [[20, 20, 20], [150, 150, 150], [85, 85, 85]]])
    for defuzz in ("weighted_average", "centroid"):
        out = evaluate(thetas, x, defuzz=defuzz)
        assert np.isfinite(out).all()
        assert out.min() >= 6.7 - 1e-12 and out.max() <= 16.7 + 1e-12


from fuzzy import LOWER, UPPER  # noqa: E402

LOWER_UPPER_CORNERS = np.array([np.where(np.arange(30) % 2 == k, LOWER, UPPER) for k in (0, 1)] + [LOWER, UPPER])


@pytest.mark.parametrize("defuzz", ["weighted_average", "centroid"])
@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_no_rule_fires_gives_the_middle_of_the_range(defuzz, backend):
    # Razor-thin, steep input sets: at 85 cm every grade underflows to 0.
    theta = PAPER_INITIAL.copy()
    theta[[0, 3, 6, 9, 12, 15]] = 1e-3
    theta[[1, 4, 7, 10, 13, 16]] = 50.0
    with np.errstate(over="ignore"):
        out = evaluate(theta, np.array([[85.0, 85.0, 85.0], [20.0, 20.0, 20.0]]), defuzz=defuzz, backend=backend)
    assert np.array_equal(out[0], [11.7, 11.7])
    assert not np.allclose(out[1], 11.7)  # at a set's centre a rule fires


@pytest.mark.parametrize(
    "theta, x, match",
    [
        (PAPER_INITIAL, [[np.nan, 50, 50]], "non-finite input"),
        (PAPER_INITIAL, [[np.inf, 50, 50]], "non-finite input"),
        (PAPER_INITIAL, [[50, 50]], "shape"),
        (PAPER_INITIAL[:10], [[50, 50, 50]], "theta must have shape"),
        (np.where(np.arange(30) == 1, 0.0, PAPER_INITIAL), [[50, 50, 50]], "non-positive.*d_f.near.b"),
        (np.where(np.arange(30) == 3, np.nan, PAPER_INITIAL), [[50, 50, 50]], "non-finite.*d_f.far.a"),
    ],
)
def test_bad_input_raises_value_error(theta, x, match):
    with pytest.raises(ValueError, match=match):
        evaluate(theta, np.asarray(x, float))


def test_bad_options_raise_value_error():
    x = np.array([[50.0, 50.0, 50.0]])
    for kwargs, match in [
        ({"defuzz": "mom"}, "defuzz"),
        ({"and_op": "max"}, "and_op"),
        ({"resolution": 1}, "resolution"),
        ({"backend": "cuda"}, "backend"),
    ]:
        with pytest.raises(ValueError, match=match):
            evaluate(PAPER_INITIAL, x, **kwargs)
    with pytest.raises(ValueError, match="candidate rows"):
        evaluate(np.stack([PAPER_INITIAL] * 3), np.ones((2, 4, 3)) * 50)
    with pytest.raises(ValueError, match="non-finite"):
        compile_controller(PAPER_INITIAL).evaluate_one(float("nan"), 50, 50)


def test_weighted_average_ignores_output_widths_and_slopes(rng):
    """Equation 8 uses only the consequent centres: the outputs' a and b are inert."""
    x = rng.uniform(20, 150, (200, 3))
    other = PAPER_TUNED.copy()
    other[[18, 19, 21, 22, 24, 25, 27, 28]] = [2, 1, 4.9, 3.4, 3, 1.5, 2.2, 3.1]
    assert np.array_equal(evaluate(PAPER_TUNED, x), evaluate(other, x))
    assert not np.allclose(evaluate(PAPER_TUNED, x, defuzz="centroid"), evaluate(other, x, defuzz="centroid"))


def test_output_universe():
    u = output_universe(1001)
    assert u[0] == 6.7 and u[-1] == 16.7 and u.size == 1001


def test_same_input_same_bits(rng):
    x = rng.uniform(20, 150, (100, 3))
    thetas = random_thetas(rng, 3)
    for defuzz in ("weighted_average", "centroid"):
        assert np.array_equal(evaluate(thetas, x, defuzz=defuzz), evaluate(thetas, x, defuzz=defuzz))
