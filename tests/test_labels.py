"""Each task kind's run names only what its job drove: its arenas, its backend and profile, its settings."""

from __future__ import annotations

import shutil

import pandas as pd
import pytest
from mlflow.tracking import MlflowClient
from test_configs import CONF, job_config

from pipeline import jobs

TINY_TUNING = ["task=tune", "env=obstacles", "threads=1", "tuning=tables", "tuning.pop_size=4", "tuning.max_iter=1"]
TINY_TUNING += ["tuning.seeds=[0]", "tuning.training.sparse=1", "tuning.training.dense=0"]
TINY_TUNING += ["tuning.training.validation_sparse=1", "tuning.training.validation_dense=0"]


def newest_run(tmp_path):
    client = MlflowClient(f"sqlite:///{tmp_path / 'mlflow.db'}")
    runs = client.search_runs([client.get_experiment_by_name("fuzzy-wdo").experiment_id], order_by=["start_time DESC"])
    return client, runs[0]


def test_an_episodes_run_names_its_arena_backend_and_profile(tmp_path):
    jobs.run_job(job_config(tmp_path, "controller=t1sfls", "env=walls", "sim=kinematic", "figures=false"))
    _, run = newest_run(tmp_path)
    tags, params = run.data.tags, run.data.params
    assert tags["kind"] == "episodes" and tags["env"] == "walls" and tags["figure"].startswith("Figs 9 and 19")
    assert (tags["sim"], tags["profile"]) == ("kinematic", "ideal")
    assert params["env.name"] == "walls" and params["episodes.count"] == "1"
    assert not any(key.startswith(("suite.", "report.")) for key in params)


@pytest.mark.parametrize("controller, in_arena", [("fwdo_arena", True), ("fwdo", False)])
@pytest.mark.slow
def test_a_tuning_run_names_the_job_arena_only_when_it_tuned_in_it(tmp_path, controller, in_arena):
    # sim=pybullet_real: the tuning still drives kinematic rollouts of the ideal robot, and says so
    jobs.run_job(job_config(tmp_path, f"controller={controller}", "sim=pybullet_real", *TINY_TUNING))
    _, run = newest_run(tmp_path)
    tags, params = run.data.tags, run.data.params
    assert tags["kind"] == "tuning" and (tags["sim"], tags["profile"]) == ("kinematic", "ideal")
    assert ("env" in tags, "figure" in tags, "env.name" in params) == (in_arena,) * 3
    assert in_arena == ("obstacles" in run.info.run_name) and in_arena != ("training pools" in run.info.run_name)
    assert params["sim.dt_s"] == "0.1" and "sim._target_" not in params and "sim.profile" not in params
    assert not any(key.startswith(("suite.", "episodes.", "report.")) for key in params)


@pytest.mark.slow
def test_a_suite_drives_the_backend_sim_selects_and_names_no_job_arena(tmp_path):
    """``sim=pybullet_real``: every arena under PyBullet with the khepera_real profile, as a single job drives;
    its rows equal the physics check's (the same backend, profile and seed) and differ from kinematics."""
    folder = tmp_path / "mine"
    folder.mkdir()
    shutil.copy(CONF / "env" / "obstacles.yaml", folder / "obstacles.yaml")
    suite = ["task=suite", f"suite.dir={folder}", "controller=t1sfls", "threads=1"]
    tables = {}
    for sim in ("kinematic", "pybullet_real"):
        jobs.run_job(job_config(tmp_path, *suite, f"sim={sim}", "suite.physics=1"))
        client, run = newest_run(tmp_path)
        tags, params = run.data.tags, run.data.params
        assert (
            tags["kind"] == "suite"
            and tags["suite_level"] == "dir"
            and tags["physics_check"] == "pybullet khepera_real"
        )
        assert "env" not in tags and "figure" not in tags and not any(key.startswith("env.") for key in params)
        assert tags["sim"] == ("pybullet" if sim == "pybullet_real" else "kinematic")
        assert tags["profile"] == ("khepera_real" if sim == "pybullet_real" else "ideal")
        assert tags["sim"] in run.info.run_name
        read = {
            name: pd.read_csv(client.download_artifacts(run.info.run_id, name, str(tmp_path / sim)))
            for name in ("suite.csv", "physics.csv")
        }
        tables[sim] = read
    physics = tables["pybullet_real"]
    assert physics["suite.csv"]["path_length_cm"].iloc[0] == physics["physics.csv"]["path_length_cm"].iloc[0]
    assert physics["suite.csv"]["path_length_cm"].iloc[0] != tables["kinematic"]["suite.csv"]["path_length_cm"].iloc[0]
