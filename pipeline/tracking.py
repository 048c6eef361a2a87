"""MLflow tracking: the store, one run per job, the parent run of a multirun.

Everything goes through an explicit ``MlflowClient`` (no active-run global
state).  MLflow is imported inside the functions: ``import mlflow`` and its
SQLite store take 2-4 s here, and ``--help``, ``--cfg job`` or a config error
should not pay it.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any, Mapping

PROJECT_ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")  # a bar per downloaded file floods logs
PARENT_FILE = ".mlflow_parent_run"  # in a multirun's sweep dir: the parent run's id
# Without it MLflow 3's UI opens an experiment in its GenAI view; the value is one of the UI's own.
EXPERIMENT_KIND = {"mlflow.experimentKind": "custom_model_development"}


def tracking_uri(configured: str | None) -> str:
    """``tracking.uri``, else ``MLFLOW_TRACKING_URI``, else the project's SQLite store under outputs/."""
    if configured:
        return configured
    if os.environ.get("MLFLOW_TRACKING_URI"):
        return os.environ["MLFLOW_TRACKING_URI"]
    return f"sqlite:///{PROJECT_ROOT / 'outputs' / 'mlflow.db'}"


def client(uri: str):
    """A client on the store, creating the folder of a new SQLite file first."""
    from mlflow.tracking import MlflowClient

    if uri.startswith("sqlite:///"):
        Path(uri[len("sqlite:///") :]).parent.mkdir(parents=True, exist_ok=True)
    return MlflowClient(tracking_uri=uri)


def experiment_id(mlflow_client, name: str, uri: str) -> str:
    """The experiment's id, creating it (artifacts under outputs/mlartifacts for a local store)."""
    found = mlflow_client.get_experiment_by_name(name)
    if found is not None:
        return found.experiment_id
    location = None
    if uri.startswith("sqlite:///"):
        location = (Path(uri[len("sqlite:///") :]).parent / "mlartifacts").as_uri()
    try:
        return mlflow_client.create_experiment(name, artifact_location=location, tags=EXPERIMENT_KIND)
    except Exception:  # another job created it meanwhile
        found = mlflow_client.get_experiment_by_name(name)
        if found is None:
            raise
        return found.experiment_id


def flatten(mapping: Mapping[str, Any], prefix: str = "") -> dict[str, str]:
    """Nested config -> {"a.b.c": "value"} with values as MLflow params (strings, <= 6000 chars)."""
    out = {}
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, f"{name}."))
        else:
            text = json.dumps(value) if isinstance(value, (list, tuple)) else str(value)
            out[name] = text[:6000]
    return out


class JobRun:
    """One MLflow run for one Hydra job.

    Used as a context manager: FINISHED on success, FAILED with the error as
    the ``error`` tag on an exception, KILLED on Ctrl-C.
    """

    def __init__(
        self, uri: str, experiment: str, *, run_name: str, tags: Mapping[str, str], parent_run_id: str | None = None
    ):
        self.client = client(uri)
        all_tags = {"mlflow.runName": run_name, **tags}
        if parent_run_id:
            all_tags["mlflow.parentRunId"] = parent_run_id
        exp = experiment_id(self.client, experiment, uri)
        self.run_id = self.client.create_run(exp, tags=all_tags, run_name=run_name).info.run_id

    def log_params(self, params: Mapping[str, str]) -> None:
        from mlflow.entities import Param

        items = [Param(k, str(v)) for k, v in params.items()]
        for i in range(0, len(items), 100):  # MLflow's batch limit
            self.client.log_batch(self.run_id, params=items[i : i + 100])

    def log_metrics(self, metrics: Mapping[str, float], step: int = 0) -> None:
        self._log_steps([(k, v, step) for k, v in metrics.items()])

    def log_history(self, key: str, values) -> None:
        """A metric history: ``values[i]`` at step i."""
        self._log_steps([(key, v, i) for i, v in enumerate(values)])

    def _log_steps(self, entries) -> None:
        from mlflow.entities import Metric

        now = int(time.time() * 1000)
        metrics = [Metric(k, float(v), now, step) for k, v, step in entries]
        for i in range(0, len(metrics), 500):
            self.client.log_batch(self.run_id, metrics=metrics[i : i + 500])

    def set_tags(self, tags: Mapping[str, str]) -> None:
        from mlflow.entities import RunTag

        self.client.log_batch(self.run_id, tags=[RunTag(k, str(v)) for k, v in tags.items()])

    def log_artifact(self, path: str | Path, artifact_path: str | None = None) -> None:
        self.client.log_artifact(self.run_id, str(path), artifact_path)

    def __enter__(self):
        return self

    def __exit__(self, kind, error, tb):
        if kind is None:
            self.client.set_terminated(self.run_id, "FINISHED")
        elif issubclass(kind, KeyboardInterrupt):
            self.client.set_tag(self.run_id, "error", "interrupted (Ctrl-C)")
            self.client.set_terminated(self.run_id, "KILLED")
        else:
            self.client.set_tag(self.run_id, "error", f"{kind.__name__}: {error}"[:5000])
            self.client.set_terminated(self.run_id, "FAILED")
        return False


def newest_finished_run(uri: str, experiment: str, filter_string: str) -> str | None:
    """The id of the newest FINISHED run of the experiment matching the filter, or None."""
    c = client(uri)
    exp = c.get_experiment_by_name(experiment)
    if exp is None:
        return None
    runs = c.search_runs(
        [exp.experiment_id],
        filter_string=f"{filter_string} and attributes.status = 'FINISHED'",
        order_by=["attributes.start_time DESC"],
        max_results=1,
    )
    return runs[0].info.run_id if runs else None


def download(uri: str, run_id: str, artifact_path: str, dst: str | Path) -> Path:
    """Fetch one artifact of a run into ``dst``; returns the local path."""
    Path(dst).mkdir(parents=True, exist_ok=True)
    return Path(client(uri).download_artifacts(run_id, artifact_path, str(dst)))
