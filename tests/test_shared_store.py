"""Many jobs, one store: a PostgreSQL-backed MLflow server under a parallel sweep, and the cluster launchers
(submitit in its local mode, Ray on a local instance) sweeping into one tracking server."""

from __future__ import annotations

import pytest
from servers import MlflowServer, Postgres
from test_pipeline import pipeline, runs

EIGHT = ["env=walls,obstacles,ref24_many,ref23_four", "controller=t1sfls,straight", "sim=kinematic", "threads=1"]
FOUR = ["env=walls,obstacles", "controller=t1sfls,straight", "sim=kinematic", "threads=1"]


def sweep_runs(uri):
    found = runs(uri)
    (parent,) = [r for r in found if r.data.tags.get("kind") == "sweep"]
    children = [r for r in found if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id]
    return found, parent, children


def assert_whole(uri, n_jobs):
    found, parent, children = sweep_runs(uri)
    assert len(found) == n_jobs + 1  # nothing lost, nothing twice, nothing else
    assert parent.info.status == "FINISHED" and parent.data.tags["jobs"] == str(n_jobs)
    assert [c.info.status for c in children] == ["FINISHED"] * n_jobs
    assert len({c.data.tags["overrides"] for c in children}) == n_jobs
    assert len({c.info.run_name for c in children}) == n_jobs


@pytest.mark.slow
def test_a_parallel_sweep_of_8_jobs_into_a_postgresql_backed_server_loses_and_repeats_nothing(tmp_path):
    with Postgres() as db, MlflowServer(db.uri, tmp_path / "artifacts", workers=2) as server:
        done = pipeline(
            tmp_path, *EIGHT, "hydra/launcher=joblib", "hydra.launcher.n_jobs=4", uri=server.uri, multirun=True
        )
        assert done.returncode == 0, done.stderr
        assert_whole(server.uri, 8)


LAUNCHERS = {
    "submitit_local": ["hydra/launcher=submitit_local", "hydra.launcher.timeout_min=20"],
    "ray_local": [
        "hydra/launcher=ray",
        "hydra.launcher.ray.init.address=null",  # a local Ray instance, started and stopped by the launcher
        "+hydra.launcher.ray.init.num_cpus=2",
        "+hydra.launcher.ray.init.include_dashboard=false",
        "hydra.launcher.ray.remote.num_cpus=1",
    ],
}


@pytest.mark.slow
@pytest.mark.parametrize("launcher", list(LAUNCHERS))
def test_the_cluster_launchers_run_locally_a_4_job_sweep_into_one_server(tmp_path, launcher):
    with MlflowServer(f"sqlite:///{tmp_path / 'server.db'}", tmp_path / "artifacts") as server:
        done = pipeline(tmp_path, *FOUR, *LAUNCHERS[launcher], uri=server.uri, multirun=True)
        assert done.returncode == 0, done.stderr
        assert_whole(server.uri, 4)
