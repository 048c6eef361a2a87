import numpy as np
import pytest
import yaml

from fuzzy import PAPER_RULES, parse_rules


def test_paper_rules_are_table_1():
    assert PAPER_RULES.to_strings() == [
        "FFF -> HL",
        "NNN -> LH",
        "FNF -> LH",
        "FFN -> HL",
        "NFF -> LH",
        "NNF -> LH",
        "NFN -> HL",
        "FNN -> LH",
    ]
    assert PAPER_RULES.to_list()[0] == {
        "if": {"d_f": "far", "d_l": "far", "d_r": "far"},
        "then": {"m_r": "high", "m_l": "low"},
    }
    assert PAPER_RULES.index_of("FFF") == 0 and PAPER_RULES.index_of("fnn") == 7


def test_both_forms_round_trip_through_yaml():
    from_list = parse_rules(yaml.safe_load(yaml.safe_dump(PAPER_RULES.to_list())))
    from_strings = parse_rules(PAPER_RULES.to_strings())
    assert from_list == PAPER_RULES and from_strings == PAPER_RULES
    assert parse_rules(["NNN->HH"]) != PAPER_RULES


@pytest.mark.parametrize(
    "spec, match",
    [
        ([], "at least one rule"),
        (["FF -> HL"], "rule 0"),
        (["FFF -> HX"], "rule 0"),
        ([{"if": {"d_f": "far", "d_l": "far"}, "then": {"m_r": "high", "m_l": "low"}}], "exactly"),
        ([{"if": {"d_f": "far", "d_l": "far", "d_r": "close"}, "then": {"m_r": "high", "m_l": "low"}}], "d_r must be"),
        (["FFF -> HL", {"when": {}}], "rule 1"),
    ],
)
def test_bad_rules_are_named(spec, match):
    with pytest.raises(ValueError, match=match):
        parse_rules(spec)


def test_rule_tables_are_read_only():
    with pytest.raises(ValueError):
        PAPER_RULES.antecedents[0, 0] = 0
    assert PAPER_RULES.antecedents.dtype == np.int64
