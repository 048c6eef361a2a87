"""Property-based tests (hypothesis): the arena loader, the fuzzy engine and the command line under bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_arena import base

from fuzzy import LOWER, OUTPUT_RANGE_CM_S, UPPER, evaluate, t1sfls
from sim import ArenaError, load_env

VALID = base()  # a valid arena with every kind of entry

junk = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(10**6), 10**6)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=6,
)


def paths(node, prefix=()):
    """Every path into a nested mapping/list: where a mutation can land."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from paths(v, (*prefix, i))


ALL_PATHS = [p for p in paths(VALID) if p]


def mutated(data, path, action, value):
    import copy

    data = copy.deepcopy(data)
    *head, last = path
    node = data
    for k in head:
        node = node[k]
    if action == "delete":
        del node[last]
    elif action == "replace":
        node[last] = value
    elif isinstance(node, dict):
        node[f"extra_{last}"] = value
    else:
        node.append(value)
    return data


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(
        st.tuples(st.sampled_from(ALL_PATHS), st.sampled_from(["delete", "replace", "add"]), junk),
        min_size=1,
        max_size=3,
    )
)
@pytest.mark.slow
def test_a_mutated_arena_file_loads_or_is_one_arena_error_line(tmp_path_factory, mutations):
    data = VALID
    for path, action, value in mutations:
        try:
            data = mutated(data, path, action, value)
        except (KeyError, IndexError, TypeError, AttributeError):  # an earlier mutation changed the way there
            continue
    path = tmp_path_factory.mktemp("arena") / "mutated.yaml"
    path.write_text(yaml.safe_dump(data))
    try:
        arena = load_env(path)
    except ArenaError as error:
        message = str(error)
        assert "\n" not in message and message.startswith(str(path)), message
    else:
        assert math.isfinite(arena.width) and arena.width > 0 and math.isfinite(arena.max_time_s)


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=200))
def test_an_arena_file_of_any_bytes_is_one_arena_error_line(tmp_path_factory, raw):
    path = tmp_path_factory.mktemp("arena") / "raw.yaml"
    path.write_bytes(raw)
    with pytest.raises(ArenaError) as error:
        load_env(path)
    assert "\n" not in str(error.value)


unit = st.floats(0.0, 1.0)
distance = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(unit, min_size=30, max_size=30),
    st.lists(st.tuples(distance, distance, distance), min_size=1, max_size=8),
    st.sampled_from(["weighted_average", "centroid"]),
    st.sampled_from(["min", "product"]),
)
def test_finite_inputs_and_parameters_in_bounds_give_wheel_speeds_in_the_output_range(share, x, defuzz, and_op):
    theta = LOWER + np.array(share) * (UPPER - LOWER)
    out = evaluate(theta, np.array(x), defuzz=defuzz, and_op=and_op)
    low, high = OUTPUT_RANGE_CM_S
    assert out.shape == (len(x), 2) and np.isfinite(out).all()
    assert (out >= low - 1e-9).all() and (out <= high + 1e-9).all()


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.tuples(distance, distance, distance), min_size=1, max_size=5),
    st.integers(0, 14),
    st.sampled_from([math.nan, math.inf, -math.inf]),
)
def test_a_non_finite_input_or_parameter_is_a_clear_error(x, where, bad):
    x = np.array(x)
    if where < 3:
        x[0, where] = bad
        with pytest.raises(ValueError, match="non-finite"):
            evaluate(LOWER, x)
    else:
        theta = np.array(LOWER, dtype=float)
        theta[where] = bad
        with pytest.raises(ValueError, match="finite"):
            evaluate(theta, x)
    system, hand_set = t1sfls(), np.array(LOWER, dtype=float)
    x3 = np.array(x)
    x3[0, min(where, 2)] = bad
    with pytest.raises(ValueError, match="finite"):
        system(hand_set, x3)


ident = st.from_regex(r"zz[a-z_]{1,8}", fullmatch=True)
bad_override = st.one_of(
    st.builds(
        lambda g, k: f"{g}.{k}=1", st.sampled_from(["controller", "sim", "optimiser", "tuning", "episodes"]), ident
    ),
    st.builds(lambda g, k: f"+{g}.{k}=1", st.sampled_from(["controller", "sim", "optimiser", "tracking"]), ident),
    st.builds(lambda k: f"{k}=1", ident),
    st.builds(lambda g, k: f"{g}={k}", st.sampled_from(["env", "controller", "sim", "optimiser", "tuning"]), ident),
    st.builds(lambda v: f"seed={v}", st.sampled_from(["abc", "1.5x", "-3", "[1]"])),
    st.builds(lambda v: f"tuning.pop_size={v}", st.integers(-5, 1)),
    st.builds(lambda v: f"episodes.count={v}", st.integers(-5, 0)),
    st.builds(lambda v: f"sensors={v}", ident),
    st.sampled_from(["seed=[", "env=walls,", "controller.gain_per_rad=nan", "tuning.seeds=[]"]),
)


@pytest.mark.slow
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(bad_override)
def test_a_bad_override_on_the_command_line_exits_2_with_no_run(tmp_path, override):
    from test_pipeline import pipeline

    done = pipeline(tmp_path, "env=walls", "controller=t1sfls", "sim=kinematic", override, store=False)
    assert done.returncode == 2, (override, done.returncode, done.stderr[-500:])
    assert "Traceback" not in done.stderr
    assert not (tmp_path / "mlflow.db").exists()
