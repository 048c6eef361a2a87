import numpy as np
import pytest

from fuzzy import params


def test_layout_index_formula():
    assert len(params.PARAM_NAMES) == 30
    for i, name in enumerate(params.PARAM_NAMES):
        assert params.param_index(*name.split(".")) == i
    assert params.PARAM_NAMES[:6] == ("d_f.near.a", "d_f.near.b", "d_f.near.c", "d_f.far.a", "d_f.far.b", "d_f.far.c")
    assert params.PARAM_NAMES[18] == "m_r.low.a" and params.PARAM_NAMES[29] == "m_l.high.c"


def test_presets_match_the_paper_tables():
    table = params.theta_to_table(params.PAPER_INITIAL)
    assert (table.loc[("d_l", "near")] == [65, 2.5, 20]).all()
    assert (table.loc[("m_l", "high")] == [5, 2.5, 16.7]).all()
    tuned = params.theta_to_table(params.PAPER_TUNED)
    assert (tuned.loc[("d_f", "near")] == [55.11, 2.14, 25]).all()  # Table 4's first block (printed "d_r")
    assert (tuned.loc[("d_r", "far")] == [60.29, 1.55, 148.9]).all()
    assert (tuned.loc[("m_r", "low")] == [3.61, 2.601, 6.515]).all()
    assert tuned.loc[("m_l", "low"), "c"] == 5.96


def test_bounds_and_the_one_published_value_outside_them():
    assert (params.LOWER < params.UPPER).all()
    assert ((params.PAPER_INITIAL >= params.LOWER) & (params.PAPER_INITIAL <= params.UPPER)).all()
    tuned = params.PAPER_TUNED
    outside = [params.PARAM_NAMES[i] for i in np.flatnonzero((tuned < params.LOWER) | (tuned > params.UPPER))]
    # docs/paper.md names only m_l.low.c = 5.96; m_r.low.c = 6.515 is below 6.7 as well.
    assert outside == ["m_r.low.c", "m_l.low.c"]


def test_presets_are_read_only():
    with pytest.raises(ValueError):
        params.PAPER_INITIAL[0] = 1.0


def test_table_dict_and_yaml_round_trip_exactly(rng, tmp_path):
    theta = params.LOWER + rng.random(30) * (params.UPPER - params.LOWER)
    assert np.array_equal(params.theta_from_table(params.theta_to_table(theta)), theta)
    assert np.array_equal(params.theta_from_dict(params.theta_to_dict(theta)), theta)
    text = params.theta_to_yaml(theta)
    assert np.array_equal(params.theta_from_yaml(text), theta)
    path = tmp_path / "theta.yaml"
    path.write_text(text)
    assert np.array_equal(params.theta_from_yaml(path), theta)
    assert np.array_equal(params.theta_from_yaml(str(path)), theta)


def test_table_rows_in_any_order():
    table = params.theta_to_table(params.PAPER_TUNED).iloc[::-1]
    assert np.array_equal(params.theta_from_table(table), params.PAPER_TUNED)


@pytest.mark.parametrize(
    "mutate, match",
    [
        (lambda t: t[:29], r"shape \(30,\)"),
        (lambda t: np.stack([t, t, t])[None], "shape"),
        (lambda t: np.where(np.arange(30) == 4, np.nan, t), "non-finite.*d_f.far.b"),
        (lambda t: np.where(np.arange(30) == 20, np.inf, t), "non-finite.*m_r.low.c"),
        (lambda t: np.where(np.arange(30) == 9, 0.0, t), "non-positive.*d_l.far.a"),
        (lambda t: np.where(np.arange(30) == 25, -1.0, t), "non-positive.*m_l.low.b"),
    ],
)
def test_validate_theta_names_the_problem(mutate, match):
    with pytest.raises(ValueError, match=match):
        params.validate_theta(mutate(params.PAPER_INITIAL.copy()))


def test_a_negative_centre_is_allowed():
    theta = params.PAPER_INITIAL.copy()
    theta[2] = -5.0
    assert params.validate_theta(theta).shape == (1, 30)


def test_bad_mapping_is_named():
    mapping = params.theta_to_dict(params.PAPER_INITIAL)
    del mapping["d_r"]["far"]["b"]
    with pytest.raises(ValueError, match="d_r.far.b"):
        params.theta_from_dict(mapping)
    with pytest.raises(ValueError, match="unknown fuzzy variable"):
        params.theta_from_dict({**params.theta_to_dict(params.PAPER_INITIAL), "d_x": {}})
