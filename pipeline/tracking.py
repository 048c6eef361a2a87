"""MLflow tracking (DESIGN section 6): the store, one run per job, parents for multiruns.

MLflow is imported inside the functions: ``import mlflow`` and its SQLite
store take 3-5 s here, and ``--help`` or ``--cfg job`` should not pay it.
Everything goes through an explicit ``MlflowClient`` (no active-run global
state); ``python -m pipeline`` runs those calls in a forked child
(:class:`StoreHelper`) that imports MLflow while the job starts.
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
    the ``error`` tag on an exception, KILLED on Ctrl-C.  ``store``: where the
    MLflow calls go (a :class:`StoreHelper`, or this process by default).
    """

    def __init__(self, uri: str, experiment: str, *, run_name: str, tags: Mapping[str, str],
                 parent_run_id: str | None = None, store: "LocalStore | StoreHelper | None" = None):
        self.uri = uri
        self.store = store or LocalStore()
        all_tags = {"mlflow.runName": run_name, **tags}
        if parent_run_id:
            all_tags["mlflow.parentRunId"] = parent_run_id
        self.run_id = self.store.call("start_run", uri, experiment, run_name, all_tags)

    def log_params(self, params: Mapping[str, str]) -> None:
        self.store.call("log_batch", self.uri, self.run_id, [], [(k, str(v)) for k, v in params.items()])

    def log_metrics(self, metrics: Mapping[str, float], step: int = 0) -> None:
        self._log_steps([(k, v, step) for k, v in metrics.items()])

    def log_history(self, key: str, values) -> None:
        """A metric history: ``values[i]`` at step i."""
        self._log_steps([(key, v, i) for i, v in enumerate(values)])

    def _log_steps(self, entries) -> None:
        import time

        now = int(time.time() * 1000)
        self.store.call("log_batch", self.uri, self.run_id, [(k, float(v), now, step) for k, v, step in entries], [])

    def set_tags(self, tags: Mapping[str, str]) -> None:
        self.store.call("set_tags", self.uri, self.run_id, {k: str(v) for k, v in tags.items()})

    def log_artifact(self, path: str | Path, artifact_path: str | None = None) -> None:
        self.store.call("log_artifact", self.uri, self.run_id, str(path), artifact_path)

    def __enter__(self):
        return self

    def __exit__(self, kind, error, tb):
        if kind is None:
            self.store.call("set_terminated", self.uri, self.run_id, "FINISHED")
        elif issubclass(kind, KeyboardInterrupt):
            self.store.call("set_tags", self.uri, self.run_id, {"error": "interrupted (Ctrl-C)"})
            self.store.call("set_terminated", self.uri, self.run_id, "KILLED")
        else:
            self.store.call("set_tags", self.uri, self.run_id, {"error": f"{kind.__name__}: {error}"[:5000]})
            self.store.call("set_terminated", self.uri, self.run_id, "FAILED")
        return False


def newest_finished_run(uri: str, experiment: str, filter_string: str, store=None) -> str | None:
    """The id of the newest FINISHED run of the experiment matching the filter, or None."""
    return (store or LocalStore()).call("newest_finished", uri, experiment, filter_string)


def download(uri: str, run_id: str, artifact_path: str, dst: str | Path, store=None) -> Path:
    """Fetch one artifact of a run into ``dst``; returns the local path."""
    return Path((store or LocalStore()).call("download", uri, run_id, artifact_path, str(dst)))


# The calls a job makes, with plain values in and out: a StoreHelper carries them over a pipe, and
# its caller must not unpickle MLflow's entities or exceptions (that would import MLflow there too).

def _start_run(c, uri, experiment, run_name, tags) -> str:
    return c.create_run(experiment_id(c, experiment, uri), tags=tags, run_name=run_name).info.run_id


def _log_batch(c, uri, run_id, metrics, params) -> None:
    """Metrics (key, value, timestamp ms, step) and params (key, value), in batches of MLflow's limits."""
    from mlflow.entities import Metric, Param

    for i in range(0, len(params), 100):
        c.log_batch(run_id, params=[Param(k, v) for k, v in params[i:i + 100]])
    for i in range(0, len(metrics), 500):
        c.log_batch(run_id, metrics=[Metric(*m) for m in metrics[i:i + 500]])


def _set_tags(c, uri, run_id, tags) -> None:
    for k, v in tags.items():
        c.set_tag(run_id, k, v)


def _newest_finished(c, uri, experiment, filter_string) -> str | None:
    exp = c.get_experiment_by_name(experiment)
    if exp is None:
        return None
    runs = c.search_runs([exp.experiment_id], filter_string=f"{filter_string} and attributes.status = 'FINISHED'",
                         order_by=["attributes.start_time DESC"], max_results=1)
    return runs[0].info.run_id if runs else None


_CALLS = {"start_run": _start_run, "log_batch": _log_batch, "set_tags": _set_tags,
          "log_artifact": lambda c, uri, run_id, path, artifact_path: c.log_artifact(run_id, path, artifact_path),
          "set_terminated": lambda c, uri, run_id, status: c.set_terminated(run_id, status),
          "newest_finished": _newest_finished,
          "download": lambda c, uri, run_id, path, dst: c.download_artifacts(run_id, path, dst)}


class LocalStore:
    """The job's MLflow calls in this process (MLflow imported on the first)."""

    def __init__(self):
        self._clients = {}

    def call(self, name: str, uri: str, *args):
        if uri not in self._clients:
            self._clients[uri] = client(uri)
        return _CALLS[name](self._clients[uri], uri, *args)


class TrackingError(RuntimeError):
    """An MLflow call failed in the StoreHelper (type and message of the original error)."""


class StoreHelper:
    """The job's MLflow calls served by a forked child that imports MLflow while this process starts.

    Importing MLflow and its SQLite store's modules takes 3-5 s here, a third of
    a short job; forked before Hydra composes, the child does it on the other
    core.  Calls go over a pipe with plain values both ways (see ``_CALLS``);
    errors come back as :class:`TrackingError`.  The child ignores Ctrl-C, so
    the job can still end its run KILLED, and leaves when the pipe closes.
    """

    def __init__(self):
        import multiprocessing

        context = multiprocessing.get_context("fork")
        self._conn, child = context.Pipe()
        self._process = context.Process(target=_serve, args=(child, self._conn), daemon=True, name="mlflow-store")
        self._process.start()
        child.close()
        self._unanswered = 0

    def call(self, name: str, uri: str, *args):
        while self._unanswered:  # a call interrupted (Ctrl-C) while waiting: its answer comes first
            self._conn.recv()
            self._unanswered -= 1
        self._conn.send((name, uri, args))
        self._unanswered += 1
        ok, value = self._conn.recv()
        self._unanswered -= 1
        if not ok:
            raise TrackingError(value)
        return value

    def __reduce__(self):
        # a launcher that pickles the job function (joblib) gets an in-process store instead
        return LocalStore, ()

    def __enter__(self):
        return self

    def __exit__(self, kind, error, tb):
        """Every call has been answered by now; the child leaves at the end of its input."""
        self._conn.close()
        if kind is not None:  # e.g. a config error while the child still imports MLflow: do not wait for it
            self._process.terminate()
        self._process.join(timeout=10)
        if self._process.is_alive():
            self._process.kill()
            self._process.join()
        return False


def _serve(conn, parent_end) -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent_end.close()  # the fork's copy of the job's end: else the job closing its end is no end of input
    store = LocalStore()
    import mlflow.store.tracking.sqlalchemy_store  # noqa: F401 - the slow imports, done before the first call
    from mlflow.tracking import MlflowClient  # noqa: F401

    while True:
        try:
            name, uri, args = conn.recv()
        except EOFError:
            return
        try:
            conn.send((True, store.call(name, uri, *args)))
        except Exception as error:  # noqa: BLE001 - every error goes back to the caller, as text
            conn.send((False, f"{type(error).__name__}: {error}"))


def store_helper(wanted: bool):
    """A :class:`StoreHelper` when ``wanted`` and the platform can fork, else None (calls stay in-process)."""
    import multiprocessing

    return StoreHelper() if wanted and "fork" in multiprocessing.get_all_start_methods() else None
