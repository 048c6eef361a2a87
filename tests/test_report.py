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


class OneSweep:
    """What ``trajectory_figure`` reads of a store: a sweep that made table 6 alone (``RUNS`` and one more)."""

    uri = "sqlite:///unused.db"

    def __init__(self):
        arena = job("obstacles", "fwdo_arena", "kinematic", "ideal", 170.0, 7, "g")
        self.jobs = pd.concat([RUNS, pd.DataFrame([arena | {"controller_label": "Fuzzy-WDO (in-arena)"}])])

    def of(self, table):
        return self.jobs if table == "table6" else pd.DataFrame(columns=report.COLUMNS)


def test_the_trajectory_figure_has_a_panel_per_arena_driven_each_with_every_controller_driven_in_it(
    tmp_path, monkeypatch
):
    def download(uri, run_id, path, folder):
        folder.mkdir(parents=True, exist_ok=True)
        pd.DataFrame({"x": [50.0, 60.0], "y": [50.0, 55.0]}).to_csv(folder / "t.csv", index=False)
        return folder / "t.csv"

    monkeypatch.setattr(report.tracking, "download", download)
    fig = report.trajectory_figure(OneSweep(), tmp_path)
    assert [ax.get_title() for ax in fig.axes] == ["obstacles (kinematic, ideal)", "walls (kinematic, ideal)"]
    drawn = [set(ax.get_legend_handles_labels()[1]) for ax in fig.axes]
    assert {"t1sfls", "fwdo", "Fuzzy-WDO (in-arena)"} <= drawn[0] and "t1sfls" in drawn[1]
    assert drawn[1] & {"fwdo", "Fuzzy-WDO (in-arena)"} == set()  # walls: only T1-SFLS was driven there
    assert (
        report.trajectory_figure(type("Empty", (OneSweep,), {"of": lambda self, t: self.jobs[:0]})(), tmp_path) is None
    )
