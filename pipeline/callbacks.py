"""Hydra callbacks: the places a run writes, checked first; the parent MLflow run of a multirun.

Hydra turns a callback's exceptions into warnings, so the jobs do their own
logging and only look here for a parent: a job finds the parent run's id in
the sweep directory and runs as its child.  The parent carries the experiment's
name and the report tables it makes (its ``tables`` setting): the report builds
each table from the newest finished sweep that makes it.
"""

from __future__ import annotations

import math
import os
import socket
import sys
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig


def job_overrides(overrides) -> str:
    """A job's overrides as its run's ``overrides`` tag: what tells it apart in its sweep (``resume`` left out)."""
    return " ".join(sorted(o for o in overrides if not o.startswith("resume=")))


SIZE_FILE = ".sweep_jobs"  # in a multirun's sweep dir: how many jobs it has (for each job's "[k/N]")


def sweep_size(config: DictConfig) -> int:
    """How many jobs the basic sweeper makes of the experiment's and the command line's sweeps (a key on the
    command line replaces the experiment's, as in the sweeper)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    given = [f"{k}={v}" for k, v in (config.hydra.sweeper.get("params") or {}).items()]
    given += list(config.hydra.overrides.task)
    values = {}
    for override in OverridesParser.create().parse_overrides(given):
        values[override.get_key_element()] = (
            len(list(override.sweep_string_iterator())) if override.is_sweep_override() else 1
        )
    return math.prod(values.values())


def nearest_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def check_places(config: DictConfig, job_dir: str) -> None:
    """Exit 2 in one line, before Hydra makes the job's folder, when it or the SQLite store's folder cannot be
    written (the store itself is made by the job: a config error should not wait for MLflow)."""
    from . import store, tracking
    from .errors import ConfigError

    uri = tracking.tracking_uri(config.tracking.uri)
    try:
        job_base = nearest_existing(Path(job_dir).absolute())
        store.check_folder(job_base, make=False, what=f"the job's folder {job_dir} cannot be made:")
        if (db := store.sqlite_file(uri)) is not None:
            store.check_folder(db.parent, make=uri == tracking.DEFAULT_URI, what="the tracking store's folder")
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)


class Places(Callback):
    """Where a run or a sweep writes, checked before Hydra makes its folder (it would fail there in a traceback)."""

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        check_places(config, config.hydra.run.dir)

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        check_places(config, config.hydra.sweep.dir)


class ParentRun(Callback):
    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        from . import tracking

        uri = tracking.tracking_uri(config.tracking.uri)
        sweep_dir = Path(config.hydra.sweep.dir)
        sweep_dir.mkdir(parents=True, exist_ok=True)
        try:
            size = sweep_size(config)
            (sweep_dir / SIZE_FILE).write_text(str(size))
            print(f"sweep {sweep_dir.name}: {size} jobs, into {uri}")
        except Exception:  # noqa: BLE001 - a sweeper of another kind: the jobs just say their number
            pass
        mlflow_client = tracking.client(uri)
        exp = tracking.experiment_id(mlflow_client, config.tracking.experiment, uri)
        if config.resume:  # the jobs say so when no such sweep exists (Hydra makes a callback's errors warnings)
            found = mlflow_client.search_runs(
                [exp], filter_string=f"tags.kind = 'sweep' and tags.sweep_id = '{config.resume}'", max_results=1
            )
            if found:
                parent = found[0].info.run_id
                mlflow_client.set_tag(parent, "host", socket.gethostname())  # this process runs it now
                mlflow_client.set_tag(parent, "pid", str(os.getpid()))
                mlflow_client.update_run(parent, status="RUNNING")
                (sweep_dir / tracking.PARENT_FILE).write_text(parent)
            return
        overrides = " ".join(config.hydra.overrides.task)
        experiment = config.hydra.runtime.choices.get("experiment") or ""
        what = f"experiment={experiment}" if experiment else "a sweep"
        tables = f"; it makes the report's {', '.join(config.tables)} tables" if config.tables else ""
        description = (
            f"{what} ({sweep_dir.name}): `python -m pipeline -m {overrides}`; its jobs are its children{tables}; "
            f"`resume={sweep_dir.name}` reruns only those not FINISHED."
        )
        run = mlflow_client.create_run(
            exp,
            run_name=" · ".join(p for p in ("sweep", experiment, sweep_dir.name) if p),
            tags={
                "mlflow.note.content": description,
                "host": socket.gethostname(),  # a sweep whose process died is marked KILLED as a job's run is
                "pid": str(os.getpid()),
                "kind": "sweep",
                "sweep_id": sweep_dir.name,
                "overrides": overrides,
                "experiment": experiment,
                "tables": ",".join(config.tables),
            },
        )
        (sweep_dir / tracking.PARENT_FILE).write_text(run.info.run_id)

    @staticmethod
    def fail(config: DictConfig, error: BaseException) -> None:
        """End the parent run FAILED, naming ``error``: the sweep stopped before its jobs (Hydra calls no
        ``on_multirun_end`` then).  When the store cannot be reached the parent stays RUNNING, and the next
        job on this host marks it KILLED (its process is gone)."""
        from . import tracking

        marker = Path(config.hydra.sweep.dir) / tracking.PARENT_FILE
        if not marker.exists():
            return
        parent = marker.read_text().strip()
        # a job's user error has printed its line and exited
        exited = isinstance(error, SystemExit)
        why = f"a job exited with status {error.code}" if exited else tracking.first_line(error)
        try:
            mlflow_client = tracking.client(tracking.tracking_uri(config.tracking.uri))
            mlflow_client.set_tag(parent, "error", why)
            mlflow_client.set_terminated(parent, "FAILED")
        except Exception:  # noqa: BLE001 - the store is what failed: the next job marks the parent KILLED
            pass

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        from . import phases, tracking

        phases.enter("sweep_end")
        marker = Path(config.hydra.sweep.dir) / tracking.PARENT_FILE
        if not marker.exists():
            return
        mlflow_client = tracking.client(tracking.tracking_uri(config.tracking.uri))
        parent = marker.read_text().strip()
        run = mlflow_client.get_run(parent)
        children = mlflow_client.search_runs(
            [run.info.experiment_id], filter_string=f"tags.mlflow.parentRunId = '{parent}'"
        )
        # a resumed sweep holds several runs of a job: it is done when one of them FINISHED
        finished = {}
        for c in children:
            key = c.data.tags.get("overrides", c.info.run_id)
            finished[key] = finished.get(key, False) or c.info.status == "FINISHED"
        failed = [k for k, done in finished.items() if not done]
        mlflow_client.set_tag(parent, "jobs", str(len(finished)))
        mlflow_client.set_tag(parent, "jobs_not_finished", str(len(failed)))
        mlflow_client.set_terminated(parent, "FAILED" if failed or not finished else "FINISHED")
        how = tracking.how_to_open(tracking.tracking_uri(config.tracking.uri), run.info.experiment_id, parent)
        print(
            f"sweep {Path(config.hydra.sweep.dir).name}: {len(finished) - len(failed)} of {len(finished)} jobs "
            f"FINISHED, under run {parent}; to see it: {how}"
        )
