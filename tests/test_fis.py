from pathlib import Path

import numpy as np
import pytest
from conftest import random_thetas

from fuzzy import PAPER_INITIAL, PAPER_RULES, PAPER_TUNED, export_fis, import_fis, parse_rules

GOLDEN = Path(__file__).parent / "data" / "paper_initial.fis"


def test_golden_file_reads_as_the_paper_controller():
    fis = import_fis(GOLDEN)
    assert np.array_equal(fis.theta, PAPER_INITIAL)
    assert fis.rules == PAPER_RULES
    assert (fis.and_op, fis.defuzz, fis.name) == ("min", "centroid", "paper_t1sfls")


def test_export_matches_the_golden_file_line_for_line():
    body = [line for line in GOLDEN.read_text().splitlines() if not line.startswith("%")]
    assert export_fis(PAPER_INITIAL, name="paper_t1sfls").splitlines() == body


def test_round_trip_is_exact(rng, tmp_path):
    rules = parse_rules(["NNN -> HH", "FNF -> LH"])
    for theta in [PAPER_TUNED, *random_thetas(rng, 10)]:
        path = tmp_path / "c.fis"
        export_fis(theta, path, rules=rules, and_op="product", defuzz="weighted_average")
        fis = import_fis(path)
        assert np.array_equal(fis.theta, theta)  # bit for bit
        assert fis.rules == rules and fis.and_op == "product" and fis.defuzz == "weighted_average"


@pytest.mark.parametrize(
    "old, new, match",
    [
        ("'gbellmf',[65 2.5 20]", "'trimf',[0 20 40]", "gbellmf"),
        ("NumInputs=3", "NumInputs=2", "NumInputs=3"),
        ("2 2 2, 2 1 (1) : 1", "2 2 0, 2 1 (1) : 1", "terms 1 or 2"),
        ("2 2 2, 2 1 (1) : 1", "2 2 2, 2 1 (1) : 2", "AND"),
        ("AndMethod='min'", "AndMethod='mystery'", "AndMethod"),
        ("[65 2.5 20]", "[65 2.5]", "three parameters"),
    ],
)
def test_unsupported_files_fail_clearly(old, new, match):
    text = GOLDEN.read_text().replace(old, new, 1)
    with pytest.raises(ValueError, match=match):
        import_fis(text)


def test_python_m_fuzzy_shows_the_controller_and_writes_its_figures_and_fis(tmp_path, capsys):
    from fuzzy.__main__ import main

    assert main(str(tmp_path)) == 0
    shown = capsys.readouterr().out
    assert "before (Tables 2-3)" in shown and "wall ahead" in shown
    assert {p.name for p in tmp_path.iterdir()} >= {"membership.png", "control_surface.png", "paper_initial.fis"}
    assert import_fis(tmp_path / "paper_initial.fis").theta.tolist() == PAPER_INITIAL.tolist()
