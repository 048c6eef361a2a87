"""The report's tables from a sweep's runs, in-process (the end-to-end report is in test_experiments)."""

from __future__ import annotations

import pandas as pd
import pytest
from test_pipeline import pipeline

from pipeline import report


def job(env, controller, sim, profile, path, start, run_id):
    return {
        "run_id": run_id,
        "start": start,
        "kind": "episodes",
        "env": env,
        "controller": controller,
        "sim": sim,
        "profile": profile,
        "episodes": 5.0,
        "reached": 1.0,
        "path_length_cm": path,
        "path_length_cm_std": 1.0,
        "time_s": path / 10,
        "time_s_std": 0.1,
    }


RUNS = pd.DataFrame(
    [
        job("obstacles", "t1sfls", "kinematic", "ideal", 200.0, 1, "a"),
        job("obstacles", "fwdo", "kinematic", "ideal", 180.0, 2, "b"),
        job("obstacles", "fwdo", "kinematic", "ideal", 190.0, 3, "c"),  # the newer of two: the cell
        job("obstacles", "fwdo", "pybullet", "khepera_real", 100.0, 4, "d"),  # another backend: not table 6
        job("walls", "t1sfls", "kinematic", "ideal", 300.0, 5, "e"),
        job("walls", "t1sfls", "pybullet", "khepera_real", 306.0, 6, "f"),
    ]
)


def test_a_comparison_table_takes_its_backend_and_the_newest_run_of_each_cell():
    table = report.comparison_table(RUNS, "table6").set_index(["arena", "controller"])
    assert table.loc[("obstacles", "fwdo"), "run_id"] == "c"
    assert table.loc[("obstacles", "fwdo"), "path_ratio_to_t1sfls"] == pytest.approx(0.95)
    assert table.loc[("obstacles", "t1sfls"), "paper_path_cm"] == 78.6
    assert table.loc[("obstacles", "fwdo"), "paper_path_ratio"] == pytest.approx(74.4 / 78.6)
    assert pd.isna(table.loc[("walls", "fwdo"), "path_cm"])  # no run: an empty cell, not another backend's
    assert ("obstacles", "fwdo_paper") not in table.index  # only where a sweep drove the published parameters


def test_the_gap_table_sets_simulation_against_experiment():
    gaps = report.gap_table(RUNS).set_index(["arena", "controller"])
    assert gaps.loc[("walls", "t1sfls"), "path_gap_pct"] == pytest.approx(2.0)
    assert gaps.loc[("obstacles", "fwdo"), "real_path"] == 100.0


def test_a_report_with_nothing_to_report_is_one_line_exit_2_and_writes_nothing(tmp_path):
    out = tmp_path / "report"
    done = pipeline(tmp_path, "task=report", f"report.out_dir={out}")
    assert done.returncode == 2, done.stderr
    assert done.stderr.strip().splitlines() == [
        f"error: task=report: no finished sweeps in sqlite:///{tmp_path / 'mlflow.db'} (experiment 'fuzzy-wdo'): "
        "run an experiment first, e.g. python -m pipeline experiment=paper"
    ]
    assert not out.exists()
