"""MLflow tracking: the store, one run per job, the parent run of a multirun.

Everything goes through an explicit ``MlflowClient`` (no active-run global
state).  MLflow is imported inside the functions: ``import mlflow`` and its
SQLite store take 2-4 s here, and ``--help``, ``--cfg job`` or a config error
should not pay it.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Mapping
from urllib.parse import urlparse
from urllib.request import url2pathname

from . import phases, store
from .errors import ConfigError, TrackingError

PROJECT_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_URI = f"sqlite:///{PROJECT_ROOT / 'outputs' / 'mlflow.db'}"
os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")  # a bar per downloaded file floods logs
PARENT_FILE = ".mlflow_parent_run"  # in a multirun's sweep dir: the parent run's id
JOURNAL, SYNCED = "tracking.jsonl", "tracking.synced"  # in a job's folder: what it logged, how much reached the store
HEALTH_TIMEOUT_S = 5
# A server that is down or failing ends a call within seconds (MLflow's defaults retry for minutes).
for _name, _value in (
    ("MLFLOW_HTTP_REQUEST_MAX_RETRIES", "2"),
    ("MLFLOW_HTTP_REQUEST_BACKOFF_FACTOR", "1"),
    ("MLFLOW_HTTP_REQUEST_TIMEOUT", "30"),
):
    os.environ.setdefault(_name, _value)
# Without it MLflow 3's UI opens an experiment in its GenAI view; the value is one of the UI's own.
EXPERIMENT_KIND = {"mlflow.experimentKind": "custom_model_development"}


def tracking_uri(configured: str | None) -> str:
    """``tracking.uri``, else ``MLFLOW_TRACKING_URI``, else the project's SQLite store under outputs/."""
    if configured:
        return configured
    if os.environ.get("MLFLOW_TRACKING_URI"):
        return os.environ["MLFLOW_TRACKING_URI"]
    return DEFAULT_URI


def client(uri: str):
    """A client on the store; an SQLite one is made whole first (the default one's folder made too)."""
    from mlflow.tracking import MlflowClient

    store.ready(uri, make_folder=uri == DEFAULT_URI)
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
    """One MLflow run for one Hydra job, journaled in its output folder.

    Used as a context manager: FINISHED on success, FAILED with the error as the ``error`` tag on an
    exception, KILLED on Ctrl-C or SIGTERM.  Every call is appended to ``<folder>/tracking.jsonl`` before it goes to
    the store, and the count that reached it kept in ``<folder>/tracking.synced``: when the store fails
    mid-job the job goes on writing its folder only, ends with :class:`TrackingError`, and :func:`sync`
    logs the rest when the store is back.  The run carries the ``host`` and ``pid`` of its process, so that
    a later job can tell a run whose process died (:func:`mark_dead_runs`).
    """

    def __init__(
        self,
        uri: str,
        experiment: str,
        *,
        run_name: str,
        tags: Mapping[str, str],
        folder: Path,
        parent_run_id: str | None = None,
    ):
        self.uri, self.folder, self.failure = uri, Path(folder), None
        self.folder.mkdir(parents=True, exist_ok=True)
        self.client = client(uri)
        all_tags = {"mlflow.runName": run_name, "host": socket.gethostname(), "pid": str(os.getpid()), **tags}
        if parent_run_id:
            all_tags["mlflow.parentRunId"] = parent_run_id
        with reaching(uri):
            exp = experiment_id(self.client, experiment, uri)
            mark_dead_runs(self.client, exp)
            self.run_id = self.client.create_run(exp, tags=all_tags, run_name=run_name).info.run_id
        self.experiment_id = exp
        created = {"op": "create", "uri": uri, "run_id": self.run_id, "experiment_id": exp}
        (self.folder / JOURNAL).write_text(json.dumps(created) + "\n")
        self._entries = 1
        (self.folder / SYNCED).write_text("1")

    def log_params(self, params: Mapping[str, str]) -> None:
        self._do({"op": "params", "params": {k: str(v) for k, v in params.items()}})

    def log_metrics(self, metrics: Mapping[str, float], step: int = 0) -> None:
        self._do({"op": "metrics", "metrics": [[k, float(v), step] for k, v in metrics.items()]})

    def log_steps(self, steps) -> None:
        """Metric histories in one call: ``steps[i]`` (a mapping of metrics) at step i."""
        metrics = [[k, float(v), i] for i, row in enumerate(steps) for k, v in row.items()]
        self._do({"op": "metrics", "metrics": metrics})

    def set_tags(self, tags: Mapping[str, str]) -> None:
        self._do({"op": "tags", "tags": {k: str(v) for k, v in tags.items()}})

    def log_artifact(self, path: str | Path, artifact_path: str | None = None) -> None:
        """Log a file of the run's folder (kept there: :func:`sync` may send it later)."""
        phases.enter("artifacts")
        relative = Path(path).resolve().relative_to(self.folder.resolve())
        self._do({"op": "artifact", "path": relative.as_posix(), "artifact_path": artifact_path})

    def _do(self, entry: dict) -> None:
        with open(self.folder / JOURNAL, "a", encoding="utf-8") as journal:
            journal.write(json.dumps(entry) + "\n")
        self._entries += 1
        if self.failure is not None:
            return
        try:
            push(self.client, self.run_id, self.folder, entry)
        except Exception as error:  # noqa: BLE001 - a store fails in many ways; the journal keeps all
            self.failure = error
            return
        (self.folder / SYNCED).write_text(str(self._entries))

    def __enter__(self):
        return self

    def __exit__(self, kind, error, tb):
        if kind is None:
            self._do({"op": "end", "status": "FINISHED"})
        elif issubclass(kind, KeyboardInterrupt):  # Ctrl-C, or SIGTERM as errors.Terminated
            self._do({"op": "tags", "tags": {"error": str(error) or "interrupted (Ctrl-C)"}})
            self._do({"op": "end", "status": "KILLED"})
        else:
            self._do({"op": "tags", "tags": {"error": f"{kind.__name__}: {error}"[:5000]}})
            self._do({"op": "end", "status": "FAILED"})
        if self.failure is not None and kind is None:
            raise TrackingError(
                f"tracking store {self.uri} failed mid-job ({first_line(self.failure)}); the job's results are "
                f"in {self.folder}: `python -m pipeline task=sync run_dir={self.folder}` logs them when it is back"
            )
        return False


def push(mlflow_client, run_id: str, folder: Path, entry: dict) -> None:
    """Send one journal entry to the store."""
    from mlflow.entities import Metric, Param, RunTag

    op = entry["op"]
    if op == "params":
        items = [Param(k, v) for k, v in entry["params"].items()]
        for i in range(0, len(items), 100):  # MLflow's batch limit
            mlflow_client.log_batch(run_id, params=items[i : i + 100])
    elif op == "metrics":
        now = int(time.time() * 1000)
        items = [Metric(k, v, now, step) for k, v, step in entry["metrics"]]
        for i in range(0, len(items), 500):
            mlflow_client.log_batch(run_id, metrics=items[i : i + 500])
    elif op == "tags":
        mlflow_client.log_batch(run_id, tags=[RunTag(k, v) for k, v in entry["tags"].items()])
    elif op == "artifact":
        upload(mlflow_client, run_id, folder / entry["path"], entry["artifact_path"])
    elif op == "end":
        mlflow_client.set_terminated(run_id, entry["status"])


def upload(mlflow_client, run_id: str, path: Path, artifact_path: str | None) -> None:
    """Log one file as an artifact.  Into a local artifact folder it goes whole: copied beside the run's
    artifacts, then moved among them (MLflow copies in place, so a kill would list a file cut short)."""
    root = mlflow_client.get_run(run_id).info.artifact_uri
    if not root.startswith("file:"):
        mlflow_client.log_artifact(run_id, str(path), artifact_path)
        return
    artifacts = Path(url2pathname(urlparse(root).path))
    folder = artifacts / (artifact_path or "")
    folder.mkdir(parents=True, exist_ok=True)
    part = artifacts.parent / f".{path.name}.part"
    shutil.copyfile(path, part)
    os.replace(part, folder / path.name)


def sync(folder: Path) -> tuple[str, str, str, int]:
    """Log what a job's folder holds and its store has not got (:class:`JobRun`):
    (store, experiment id, run id, entries sent)."""
    folder = Path(folder)
    journal, synced = folder / JOURNAL, folder / SYNCED
    if not journal.is_file():
        raise ConfigError(f"run_dir={folder}: no {JOURNAL} there (not a job's output folder)")
    entries = [json.loads(line) for line in journal.read_text(encoding="utf-8").splitlines() if line.strip()]
    done = int(synced.read_text()) if synced.is_file() else 1
    uri, experiment, run_id = entries[0]["uri"], entries[0]["experiment_id"], entries[0]["run_id"]
    mlflow_client = client(uri)
    with reaching(uri):
        for k in range(done, len(entries)):
            push(mlflow_client, run_id, folder, entries[k])
            synced.write_text(str(k + 1))
    return uri, experiment, run_id, len(entries) - done


def mark_dead_runs(mlflow_client, experiment: str) -> None:
    """Mark KILLED the experiment's RUNNING runs started on this host by a process that no longer exists."""
    host = socket.gethostname()
    running = mlflow_client.search_runs(
        [experiment], filter_string=f"attributes.status = 'RUNNING' and tags.host = '{host}'", max_results=1000
    )
    for run in running:
        pid = run.data.tags.get("pid", "")
        if pid.isdigit() and not _alive(int(pid)):
            mlflow_client.set_tag(run.info.run_id, "error", f"its process ({host}, pid {pid}) died")
            mlflow_client.set_terminated(run.info.run_id, "KILLED")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def first_line(error: BaseException) -> str:
    text = str(error).strip()
    return text.splitlines()[0][:300] if text else type(error).__name__


@contextmanager
def reaching(uri: str):
    """Turn the store's failures (unreachable, refusing, broken) into one :class:`TrackingError` line."""
    from mlflow.exceptions import MlflowException

    try:
        yield
    except (MlflowException, OSError) as error:
        raise TrackingError(f"tracking store {uri}: {first_line(error)}") from None


def how_to_open(uri: str, experiment_id: str, run_id: str) -> str:
    """The one command (a local store) or address (a server) that shows the run in MLflow's UI."""
    if uri.startswith(("http://", "https://")):
        return f"{uri.rstrip('/')}/#/experiments/{experiment_id}/runs/{run_id}"
    return f"mlflow ui --backend-store-uri {uri}"


def check_store(uri: str) -> None:
    """Fail fast, naming the URI, when a tracking server does not answer its health check; an SQLite store
    is made whole here, before the job's work (:func:`store.ready`)."""
    store.ready(uri, make_folder=uri == DEFAULT_URI)
    if not uri.startswith(("http://", "https://")):
        return
    import requests

    try:
        response = requests.get(f"{uri.rstrip('/')}/health", timeout=HEALTH_TIMEOUT_S)
        response.raise_for_status()
    except requests.RequestException as error:
        reason = type(error).__name__ if not isinstance(error, requests.HTTPError) else str(error)
        raise TrackingError(f"tracking server {uri} does not answer ({reason})") from None


def newest_run_with_tag(uri: str, experiment: str, tag: str, value: str) -> str | None:
    """The id of the newest run of the experiment tagged ``tag = value``, FINISHED or still RUNNING, or None."""
    c = client(uri)
    exp = c.get_experiment_by_name(experiment)
    if exp is None:
        return None
    runs = c.search_runs(
        [exp.experiment_id],
        filter_string=f"tags.{tag} = '{value}' and attributes.status != 'FAILED' and attributes.status != 'KILLED'",
        order_by=["attributes.start_time DESC"],
        max_results=1,
    )
    return runs[0].info.run_id if runs else None


def download(uri: str, run_id: str, artifact_path: str, dst: str | Path, *, root: str | None = None) -> Path:
    """Fetch one artifact of a run into ``dst``; returns the local path.  ``root``: the run's artifact URI, when
    the caller has it (a search's runs carry it), saving the query.  Read from that root: a ``runs:/`` URI
    costs MLflow two more queries (the run again, and its logged models), and a report makes hundreds."""
    import mlflow.artifacts

    Path(dst).mkdir(parents=True, exist_ok=True)
    root = (root or client(uri).get_run(run_id).info.artifact_uri).rstrip("/")
    found = mlflow.artifacts.download_artifacts(f"{root}/{artifact_path}", dst_path=str(dst), tracking_uri=uri)
    return Path(found)
