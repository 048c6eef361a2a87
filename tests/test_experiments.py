"""Every experiment file runs, at a tiny budget, into one temporary store; then the report has every table."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from test_pipeline import pipeline, runs

CONF = Path(__file__).parents[1] / "conf" / "experiment"
TINY = ["optimiser.pop_size=4", "optimiser.max_iter=1", "optimiser.seeds=[0]", "optimiser.training.arenas=[walls]",
        "optimiser.training.sparse=0", "optimiser.training.dense=0", "optimiser.training.validation_sparse=1",
        "optimiser.training.validation_dense=0", "optimiser.training.starts_per_arena=1", "episodes.count=2",
        "suite.count=3"]
EXPERIMENTS = ["table6", "fig10", "table7", "table8", "table9", "table10_11", "tables4_5", "tuners", "suite", "paper"]


def sweep_size(name: str) -> int:
    params = yaml.safe_load((CONF / f"{name}.yaml").read_text())["hydra"]["sweeper"]["params"]
    return math.prod(len(str(v).split(",")) for v in params.values())


def test_every_experiment_file_is_listed():
    assert sorted(EXPERIMENTS) == sorted(p.stem for p in CONF.glob("*.yaml"))


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return tmp_path_factory.mktemp("experiments")


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_the_experiment_runs_as_one_sweep_of_finished_jobs(store, name):
    uri = f"sqlite:///{store / 'mlflow.db'}"
    before = {r.info.run_id for r in runs(uri)}
    done = pipeline(store, f"experiment={name}", *TINY, f"hydra.sweep.dir={store / name}", uri=uri)
    assert done.returncode == 0, done.stderr[-3000:]
    new = [r for r in runs(uri) if r.info.run_id not in before]
    (parent,) = [r for r in new if r.data.tags.get("kind") == "sweep"]
    children = [r for r in new if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    assert parent.info.status == "FINISHED"
    assert len(children) == sweep_size(name) and all(c.info.status == "FINISHED" for c in children)
    assert all(c.data.tags["table"] == name for c in children)


def test_the_report_builds_every_table_from_the_runs(store):
    uri = f"sqlite:///{store / 'mlflow.db'}"
    out = store / "report"
    done = pipeline(store, "task=report", f"report.out_dir={out}", uri=uri)
    assert done.returncode == 0, done.stderr[-3000:]
    for table in ("tables4_5", "table6", "fig10", "table7", "table8", "table9", "tables10_11", "tuners", "suite"):
        assert (out / f"{table}.csv").exists(), table
    import pandas as pd

    table6 = pd.read_csv(out / "table6.csv")  # the paper sweep also drove the published parameters
    published = table6[table6["controller"] == "fwdo_paper"]
    assert set(published["arena"]) == {"obstacles", "walls"} and published["path_cm"].notna().all()
    ours = table6[table6["controller"] == "fwdo"].set_index("arena")["paper_path_cm"]
    assert (published.set_index("arena")["paper_path_cm"] == ours).all()
    text = (out / "report.md").read_text()
    assert "Table 6" in text and "Tables 10-11" in text and "Suite" in text
    for figure in ("trajectories.png", "membership_before_after.png", "wdo_convergence.png"):
        assert (out / figure).stat().st_size > 10_000
    assert any(r.data.tags.get("kind") == "report" and r.info.status == "FINISHED" for r in runs(uri))
