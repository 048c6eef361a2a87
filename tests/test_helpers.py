"""The job's two helper processes: kernel warm-up (pipeline.warmup) and MLflow calls (tracking.StoreHelper)."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline import tracking, warmup

ROOT = Path(__file__).parents[1]


def job_config(**changes):
    cfg = {"task": "run", "controller": {"name": "fwdo", "defuzz": "weighted_average"},
           "sim": {"backend": "pybullet"}}
    for key, value in changes.items():
        section, _, name = key.partition("__")
        if name:
            cfg[section] = {**cfg[section], name: value}
        else:
            cfg[section] = value
    return cfg


def test_no_helpers_for_help_config_printing_or_the_report():
    for argv in (["--help"], ["-h"], ["--cfg", "job"], ["-c", "job"], ["--info"], ["--hydra-help"],
                 ["task=report"], ["env=walls", "--cfg=job"]):
        assert not warmup.wanted(argv), argv
    assert warmup.wanted(["env=walls", "controller=fwdo"]) and warmup.wanted([])


def test_each_job_waits_for_the_kernels_it_calls():
    assert warmup.parts_for(job_config(), tuning=True) == ["weighted_average", "rollout"]
    assert warmup.parts_for(job_config()) == ["weighted_average", "pybullet"]
    assert warmup.parts_for(job_config(sim__backend="kinematic")) == ["weighted_average", "rollout"]
    assert warmup.parts_for(job_config(task="suite")) == ["weighted_average", "rollout"]
    assert warmup.parts_for(job_config(task="tune")) == []
    assert warmup.parts_for(job_config(controller={"name": "expert", "defuzz": "centroid"})) == ["pybullet"]
    assert warmup.parts_for(job_config(controller__defuzz="centroid"), tuning=True) == ["centroid", "rollout"]


def _cache_files(cache: Path) -> dict:
    return {p.name: (p.stat().st_mtime_ns, p.stat().st_size) for p in cache.rglob("*") if p.suffix in (".nbi", ".nbc")}


def test_the_warm_up_compiles_every_kernel_the_jobs_call(tmp_path):
    """After the helper ran on an empty cache, a tuning job on PyBullet and a kinematic one compile nothing."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba"),
           "MLFLOW_TRACKING_URI": f"sqlite:///{tmp_path / 'mlflow.db'}"}
    helper = subprocess.run([sys.executable, "-m", "pipeline.warmup", *warmup.PARTS], cwd=ROOT, env=env,
                            capture_output=True, text=True, timeout=600)
    assert helper.returncode == 0, helper.stderr
    assert [line for line in helper.stdout.splitlines() if line.startswith("ready")] == \
        [f"ready {part}" for part in warmup.PARTS]
    compiled = _cache_files(tmp_path / "numba")
    assert compiled
    tiny = ["optimiser.pop_size=2", "optimiser.max_iter=1", "optimiser.training.arenas=[walls]",
            "optimiser.training.sparse=0", "optimiser.training.starts_per_arena=1"]
    for job in (["controller=fwdo", *tiny], ["controller=t1sfls", "sim=kinematic"],
                ["controller=t1sfls", "controller.defuzz=centroid", "sim=kinematic"]):
        done = subprocess.run([sys.executable, "-m", "pipeline", "env=walls", *job, f"hydra.run.dir={tmp_path}"],
                              cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr
        assert _cache_files(tmp_path / "numba") == compiled, f"{job} compiled kernels the warm-up did not"


def test_a_failing_warm_up_does_not_hold_the_job_up():
    helper = warmup.Helper(["no-such-part"])
    helper.wait(["no-such-part"])  # returns: the helper ended
    helper.stop()
    assert helper.process.returncode not in (0, None)


def test_a_pickled_helper_becomes_none_and_a_pickled_store_an_in_process_one():
    # how a joblib worker sees them: no kernel helper, MLflow in its own process
    helper = warmup.Helper(["no-such-part"])
    try:
        assert pickle.loads(pickle.dumps(helper)) is None
    finally:
        helper.stop()
    with tracking.StoreHelper() as store:
        assert isinstance(pickle.loads(pickle.dumps(store)), tracking.LocalStore)


def test_the_store_helper_logs_a_run_and_reports_errors_as_one_line(tmp_path):
    from mlflow.tracking import MlflowClient

    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    (tmp_path / "note.txt").write_text("hello")
    with tracking.StoreHelper() as store:
        with tracking.JobRun(uri, "helpers", run_name="one", tags={"kind": "test"}, store=store) as run:
            run.log_params({"a.b": 1})
            run.log_metrics({"m": 2.5})
            run.log_history("h", [3.0, 2.0, 1.0])
            run.log_artifact(tmp_path / "note.txt")
        assert tracking.newest_finished_run(uri, "helpers", "tags.kind = 'test'", store) == run.run_id
        got = tracking.download(uri, run.run_id, "note.txt", tmp_path / "back", store)
        assert got.read_text() == "hello"
        with pytest.raises(tracking.TrackingError, match=r"^\w+(Exception|Error): "):
            tracking.download(uri, "0" * 32, "note.txt", tmp_path / "none", store)
        # a call interrupted while waiting (Ctrl-C): its late answer is not taken for the next call's
        store._conn.send(("newest_finished", uri, ("helpers", "tags.kind = 'nothing'")))
        store._unanswered += 1
        assert tracking.newest_finished_run(uri, "helpers", "tags.kind = 'test'", store) == run.run_id
    logged = MlflowClient(uri).get_run(run.run_id)
    assert logged.info.status == "FINISHED" and logged.data.params["a.b"] == "1"
    assert logged.data.metrics["m"] == 2.5 and logged.data.tags["kind"] == "test"
    assert [m.value for m in MlflowClient(uri).get_metric_history(run.run_id, "h")] == [3.0, 2.0, 1.0]
    assert not store._process.is_alive()


def test_the_store_helper_ends_runs_failed_with_the_error(tmp_path):
    from mlflow.tracking import MlflowClient

    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    with tracking.StoreHelper() as store:
        with pytest.raises(ValueError):
            with tracking.JobRun(uri, "helpers", run_name="bad", tags={}, store=store) as run:
                raise ValueError("boom")
    logged = MlflowClient(uri).get_run(run.run_id)
    assert logged.info.status == "FAILED" and logged.data.tags["error"] == "ValueError: boom"
