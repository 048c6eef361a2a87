"""Many jobs, one store: a PostgreSQL-backed MLflow server under a parallel sweep, and the cluster launchers
(submitit in its local mode, Ray on a local instance) sweeping into one tracking server."""

from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest
from servers import MlflowServer, Postgres
from test_pipeline import launch, pipeline, runs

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


def start_job(tmp_path, uri: str, name: str, *overrides, phases: Path | None = None):
    dirs = [f"hydra.run.dir={tmp_path / name}", f"hydra.sweep.dir={tmp_path / 'sweep'}"]
    env = {"PIPELINE_PHASES": str(phases)} if phases else None
    return launch(*overrides, *dirs, uri=uri, env=env, folder=tmp_path / "streams")


@pytest.mark.slow
def test_eight_jobs_started_at_once_on_a_fresh_postgresql_backed_server_all_finish(tmp_path):
    with Postgres() as db, MlflowServer(db.uri, tmp_path / "artifacts", workers=2) as server:
        jobs = [
            start_job(tmp_path, server.uri, f"job{i}", f"env={env}", "controller=t1sfls", "sim=kinematic")
            for i, env in enumerate(["walls", "obstacles", "ref24_many", "ref23_four"] * 2)
        ]
        done = [job.communicate(timeout=300) for job in jobs]
        assert [job.returncode for job in jobs] == [0] * 8, [err.strip().splitlines()[-1:] for _, err in done]
        found = runs(server.uri)
        assert len(found) == 8 and {r.info.status for r in found} == {"FINISHED"}


@pytest.mark.slow
def test_a_server_restarted_in_the_middle_of_a_sweep_loses_nothing_once_the_sweep_is_resumed(tmp_path):
    phases = tmp_path / "phases.txt"
    with Postgres() as db, MlflowServer(db.uri, tmp_path / "artifacts") as server:
        sweep = start_job(tmp_path, server.uri, "run", "-m", *EIGHT, phases=phases)
        while sweep.poll() is None and len(phases_of(phases, "job")) < 3:  # the third job has begun
            time.sleep(0.01)
        sweep.send_signal(signal.SIGSTOP)  # held while the server goes down: its next call meets it down
        server.stop()
        sweep.send_signal(signal.SIGCONT)
        _, stderr = sweep.communicate(timeout=300)
        assert sweep.returncode == 3, stderr  # the job in flight says the store failed, in one line
        assert stderr.strip().splitlines()[-1].startswith("error: tracking s"), stderr[-2000:]
        assert "Traceback" not in stderr
        server.start()  # the same port, the same database
        resumed = start_job(tmp_path, server.uri, "run", "-m", *EIGHT, "resume=sweep")
        out, err = resumed.communicate(timeout=300)
        assert resumed.returncode == 0, err[-2000:]
        assert "sweep sweep: 8 of 8 jobs FINISHED" in out
        found, parent, children = sweep_runs(server.uri)
        assert parent.info.status == "FINISHED" and "RUNNING" not in {r.info.status for r in found}
        finished = [c.data.tags["overrides"] for c in children if c.info.status == "FINISHED"]
        assert len(finished) == len(set(finished)) == 8  # each job once, none lost


def phases_of(path: Path, phase: str) -> list[str]:
    return [line for line in path.read_text().splitlines() if line.endswith(f" {phase}")] if path.exists() else []
