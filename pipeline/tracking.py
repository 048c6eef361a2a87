"""MLflow tracking (DESIGN section 6): the store, one run per job, parents for multiruns.

MLflow is imported inside the functions: ``import mlflow`` takes about 2 s,
and ``--help`` or ``--cfg job`` should not pay it.  Everything goes through an
explicit ``MlflowClient`` (no active-run global state).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Mapping

PROJECT_ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")  # a bar per downloaded file floods logs
PARENT_FILE = ".mlflow_parent_run"  # in a multirun's sweep dir: the parent run's id


def tracking_uri(configured: str | None) -> str:
    """``tracking.uri``, else ``MLFLOW_TRACKING_URI``, else the project's SQLite store under outputs/."""
    if configured:
        return configured
    if os.environ.get("MLFLOW_TRACKING_URI"):
        return os.environ["MLFLOW_TRACKING_URI"]
    return f"sqlite:///{PROJECT_ROOT / 'outputs' / 'mlflow.db'}"


def client(uri: str):
    """A client on the store, creating the store first if it is a new SQLite file."""
    from mlflow.tracking import MlflowClient

    if uri.startswith("sqlite:///"):
        Path(uri[len("sqlite:///"):]).parent.mkdir(parents=True, exist_ok=True)
    return MlflowClient(tracking_uri=uri)


def experiment_id(mlflow_client, name: str, uri: str) -> str:
    """The experiment's id, creating it (artifacts under outputs/mlartifacts for a local store)."""
    found = mlflow_client.get_experiment_by_name(name)
    if found is not None:
        return found.experiment_id
    location = None
    if uri.startswith("sqlite:///"):
        location = (Path(uri[len("sqlite:///"):]).parent / "mlartifacts").as_uri()
    try:
        return mlflow_client.create_experiment(name, artifact_location=location)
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

    def __init__(self, uri: str, experiment: str, *, run_name: str, tags: Mapping[str, str],
                 parent_run_id: str | None = None, mlflow_client=None):
        self.uri = uri
        self.client = mlflow_client or client(uri)
        self.experiment_id = experiment_id(self.client, experiment, uri)
        all_tags = {"mlflow.runName": run_name, **tags}
        if parent_run_id:
            all_tags["mlflow.parentRunId"] = parent_run_id
        self.run = self.client.create_run(self.experiment_id, tags=all_tags, run_name=run_name)
        self.run_id = self.run.info.run_id

    def log_params(self, params: Mapping[str, str]) -> None:
        log_batch(self.client, self.run_id, params=[(k, str(v)) for k, v in params.items()])

    def log_metrics(self, metrics: Mapping[str, float], step: int = 0) -> None:
        import time

        now = int(time.time() * 1000)
        log_batch(self.client, self.run_id, metrics=[(k, float(v), now, step) for k, v in metrics.items()])

    def log_history(self, key: str, values) -> None:
        """A metric history: ``values[i]`` at step i."""
        import time

        now = int(time.time() * 1000)
        log_batch(self.client, self.run_id, metrics=[(key, float(v), now, i) for i, v in enumerate(values)])

    def set_tags(self, tags: Mapping[str, str]) -> None:
        for k, v in tags.items():
            self.client.set_tag(self.run_id, k, str(v))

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


def log_batch(mlflow_client, run_id: str, *, metrics=(), params=()) -> None:
    """Log (key, value, timestamp, step) metrics and (key, value) params in batches.

    Plain tuples, so that a :class:`MlflowHelper` proxy can carry them; the
    MLflow entities are built where MLflow is imported.
    """
    if isinstance(mlflow_client, _Proxy):
        mlflow_client.log_batch_plain(run_id, list(metrics), list(params))
    else:
        _log_batch_plain(mlflow_client, run_id, list(metrics), list(params))


def _log_batch_plain(mlflow_client, run_id, metrics, params):
    from mlflow.entities import Metric, Param

    for i in range(0, len(params), 100):
        mlflow_client.log_batch(run_id, params=[Param(k, v) for k, v in params[i:i + 100]])
    for i in range(0, len(metrics), 500):
        mlflow_client.log_batch(run_id, metrics=[Metric(*m) for m in metrics[i:i + 500]])


def newest_finished_run(uri: str, experiment: str, filter_string: str, mlflow_client=None):
    """The newest FINISHED run of the experiment matching the filter, or None."""
    c = mlflow_client or client(uri)
    exp = c.get_experiment_by_name(experiment)
    if exp is None:
        return None
    runs = c.search_runs([exp.experiment_id], filter_string=f"{filter_string} and attributes.status = 'FINISHED'",
                         order_by=["attributes.start_time DESC"], max_results=1)
    return runs[0] if runs else None


def download(uri: str, run_id: str, artifact_path: str, dst: str | Path, mlflow_client=None) -> Path:
    """Fetch one artifact of a run into ``dst``; returns the local path."""
    return Path((mlflow_client or client(uri)).download_artifacts(run_id, artifact_path, str(dst)))


class MlflowHelper:
    """MlflowClient calls served by a child process that imports MLflow while this one works.

    Importing MLflow and its SQLite store's modules takes about 5 s here, as
    long as everything else in a short job; a forked child does it on the
    other core while Hydra composes and the simulator loads.  Calls go over a
    pipe; results and errors come back pickled.  The child ignores Ctrl-C, so
    the job can still mark its run KILLED.
    """

    def __init__(self):
        import multiprocessing

        context = multiprocessing.get_context("fork")
        self._conn, child = context.Pipe()
        self._process = context.Process(target=_serve, args=(child,), daemon=True, name="mlflow-helper")
        self._process.start()
        child.close()

    def client(self, uri: str) -> "_Proxy":
        return _Proxy(self, uri)

    def call(self, uri: str, name: str, args, kwargs):
        self._conn.send((uri, name, args, kwargs))
        ok, value = self._conn.recv()
        if ok:
            return value
        raise value

    def close(self) -> None:
        try:
            self._conn.send(None)
        except OSError:
            pass
        self._process.join(timeout=10)


class _Proxy:
    def __init__(self, helper: MlflowHelper, uri: str):
        self._helper, self._uri = helper, uri

    def __getattr__(self, name):
        def call(*args, **kwargs):
            return self._helper.call(self._uri, name, args, kwargs)

        return call


def _serve(conn) -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    import mlflow.store.tracking.sqlalchemy_store  # noqa: F401  (the slow imports, done here in parallel)
    from mlflow.tracking import MlflowClient  # noqa: F401

    clients = {}
    while True:
        try:
            message = conn.recv()
        except EOFError:
            return
        if message is None:
            return
        uri, name, args, kwargs = message
        try:
            if uri not in clients:
                clients[uri] = client(uri)
            target = clients[uri]
            result = _log_batch_plain(target, *args, **kwargs) if name == "log_batch_plain" else \
                getattr(target, name)(*args, **kwargs)
            conn.send((True, result))
        except Exception as error:  # noqa: BLE001 - every error goes back to the caller
            try:
                conn.send((False, error))
            except Exception:  # noqa: BLE001 - an error that does not pickle
                conn.send((False, RuntimeError(f"{type(error).__name__}: {error}")))
