"""Faults a user meets: a tracking server down or failing mid-job, a killed tuning, a process that died."""

from __future__ import annotations

import os
import signal
import time

import pytest
import yaml
from mlflow.tracking import MlflowClient
from servers import FailingProxy, MlflowServer, empty_store, free_port
from test_pipeline import launch, pipeline, runs

# a tuning that lasts several seconds and checkpoints every two iterations
LONG_TUNING = [
    "task=tune",
    "controller=fwdo",
    "tuning.pop_size=10",
    "tuning.max_iter=40",
    "tuning.seeds=[0,1]",
    "tuning.checkpoint_every=2",
    "tuning.training.arenas=[walls,obstacles]",
    "tuning.training.sparse=0",
    "tuning.training.starts_per_arena=2",
    "threads=1",
]


@pytest.mark.slow
def test_an_unreachable_server_is_one_line_naming_it_within_10_s(tmp_path):
    uri = f"http://127.0.0.1:{free_port()}"  # nothing listens there
    began = time.perf_counter()
    done = pipeline(tmp_path, "env=walls", "controller=t1sfls", "sim=kinematic", uri=uri)
    took = time.perf_counter() - began
    assert done.returncode == 3 and took < 10, (done.returncode, took)
    assert done.stderr.strip().splitlines() == [f"error: tracking server {uri} does not answer (ConnectionError)"]
    assert "Traceback" not in done.stdout + done.stderr


@pytest.mark.slow
def test_a_server_failing_mid_job_loses_nothing_and_sync_logs_it_when_it_is_back(tmp_path):
    with MlflowServer(f"sqlite:///{tmp_path / 'server.db'}", tmp_path / "artifacts") as server:
        with FailingProxy(server.uri, fail_after="runs/log-batch") as proxy:
            began = time.perf_counter()
            done = pipeline(tmp_path, "env=walls", "controller=t1sfls", "sim=kinematic", uri=proxy.uri)
            took = time.perf_counter() - began
            assert proxy.seen == 1 and done.returncode == 3, done.stderr
            (line,) = done.stderr.strip().splitlines()
            folder = tmp_path / "run"
            assert line.startswith(f"error: tracking store {proxy.uri} failed mid-job")
            assert f"python -m pipeline task=sync run_dir={folder}" in line and took < 60
            (run,) = runs(server.uri)
            assert run.info.status == "RUNNING" and "path_length_cm" not in run.data.metrics
            for name in ("episodes.csv", "trajectory_0.csv", "config.yaml", "tracking.jsonl"):
                assert (folder / name).is_file()
            proxy.heal()
            synced = pipeline(tmp_path, "task=sync", f"run_dir={folder}", uri=proxy.uri)
            assert synced.returncode == 0, synced.stderr
            assert f"of run {run.info.run_id} into {proxy.uri}" in synced.stdout
            again = pipeline(tmp_path, "task=sync", f"run_dir={folder}", uri=proxy.uri)
            assert "synced 0 entries" in again.stdout  # nothing twice
        (run,) = runs(server.uri)
        assert run.info.status == "FINISHED" and run.data.metrics["reached"] == 1.0
        names = {a.path for a in MlflowClient(server.uri).list_artifacts(run.info.run_id)}
        assert {"episodes.csv", "config.yaml", "trajectories"} <= names
        assert len(MlflowClient(server.uri).get_metric_history(run.info.run_id, "episode_reached")) == 1


def test_sync_without_a_job_folder_is_one_line(tmp_path):
    done = pipeline(tmp_path, "task=sync", f"run_dir={tmp_path}")
    assert done.returncode == 2 and done.stderr.strip().splitlines() == [
        f"error: run_dir={tmp_path}: no tracking.jsonl there (not a job's output folder)"
    ]


def start(tmp_path, *overrides):
    uri = empty_store(f"sqlite:///{tmp_path / 'mlflow.db'}")
    dirs = [f"hydra.run.dir={tmp_path / 'run'}", f"checkpoints={tmp_path / 'checkpoints'}"]
    return launch(*overrides, *dirs, uri=uri, folder=tmp_path / "streams")


def tuned_theta(uri, run_id, dst):
    path = MlflowClient(uri).download_artifacts(run_id, "tuned_theta.yaml", str(dst))
    with open(path) as fh:
        return yaml.safe_load(fh)  # every value as Python writes it: the same text is the same float


def wait_for_checkpoint(job, folder, name, seconds=300):
    deadline = time.time() + seconds
    while not list(folder.glob(f"*/{name}")):
        assert job.poll() is None and time.time() < deadline, "the tuning ended before it could be stopped"
        time.sleep(0.01)


@pytest.mark.slow
def test_a_job_sent_sigterm_ends_its_run_killed_at_once_in_one_line(tmp_path):
    job = start(tmp_path, *LONG_TUNING)
    wait_for_checkpoint(job, tmp_path / "checkpoints", "seed0_round0.npz")
    job.send_signal(signal.SIGTERM)
    _, stderr = job.communicate(timeout=120)
    assert job.returncode == 128 + signal.SIGTERM
    assert stderr.strip().splitlines()[-1].startswith("error: terminated (SIGTERM): the job stopped")
    assert "Traceback" not in stderr
    (run,) = runs(f"sqlite:///{tmp_path / 'mlflow.db'}")
    assert run.info.status == "KILLED" and run.data.tags["error"] == "terminated (SIGTERM)"
    assert list((tmp_path / "checkpoints").glob("*/seed0_round0.npz"))  # the same command resumes from it


@pytest.mark.slow
def test_a_killed_tuning_is_marked_killed_and_the_same_command_resumes_it_bit_for_bit(tmp_path):
    whole = pipeline(tmp_path / "whole", *LONG_TUNING)
    assert whole.returncode == 0, whole.stderr
    uri_whole = f"sqlite:///{tmp_path / 'whole' / 'mlflow.db'}"
    (done_whole,) = runs(uri_whole)

    cut = tmp_path / "cut"
    job = start(cut, *LONG_TUNING)
    wait_for_checkpoint(job, cut / "checkpoints", "seed1_round0.npz")  # well into the second seed
    os.kill(job.pid, signal.SIGKILL)
    job.wait()
    uri = f"sqlite:///{cut / 'mlflow.db'}"
    (killed,) = runs(uri)
    assert killed.info.status == "RUNNING"  # what kill -9 leaves

    resumed = pipeline(cut, *LONG_TUNING)
    assert resumed.returncode == 0, resumed.stderr
    killed_now, done = runs(uri)
    assert killed_now.info.run_id == killed.info.run_id and killed_now.info.status == "KILLED"
    assert "died" in killed_now.data.tags["error"]
    assert done.info.status == "FINISHED" and done.data.tags["tune_key"] == done_whole.data.tags["tune_key"]
    assert tuned_theta(uri, done.info.run_id, tmp_path / "a") == tuned_theta(
        uri_whole, done_whole.info.run_id, tmp_path / "b"
    )
    assert not any((cut / "checkpoints").iterdir())  # a finished tuning removes its checkpoints
