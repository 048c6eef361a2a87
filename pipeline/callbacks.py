"""Hydra callbacks: the parent MLflow run of a multirun.

Hydra turns a callback's exceptions into warnings, so the jobs do their own
logging and only look here for a parent: a job finds the parent run's id in
the sweep directory and runs as its child.  The store is created here, once,
before parallel jobs start (MLflow 3.18 races when parallel jobs create a new
SQLite store at once).  The parent carries the experiment's name and the
report tables it makes (its ``tables`` setting): the report builds each table
from the newest finished sweep that makes it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig


class ParentRun(Callback):
    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        from . import tracking

        uri = tracking.tracking_uri(config.tracking.uri)
        sweep_dir = Path(config.hydra.sweep.dir)
        sweep_dir.mkdir(parents=True, exist_ok=True)
        mlflow_client = tracking.client(uri)
        exp = tracking.experiment_id(mlflow_client, config.tracking.experiment, uri)
        overrides = " ".join(config.hydra.overrides.task)
        experiment = config.hydra.runtime.choices.get("experiment") or ""
        what = f"experiment={experiment}" if experiment else "a sweep"
        tables = f"; it makes the report's {', '.join(config.tables)} tables" if config.tables else ""
        description = (
            f"{what} ({sweep_dir.name}): `python -m pipeline -m {overrides}`; its jobs are its children{tables}."
        )
        run = mlflow_client.create_run(
            exp,
            run_name=" · ".join(p for p in ("sweep", experiment, sweep_dir.name) if p),
            tags={
                "mlflow.note.content": description,
                "kind": "sweep",
                "sweep_id": sweep_dir.name,
                "overrides": overrides,
                "experiment": experiment,
                "tables": ",".join(config.tables),
            },
        )
        (sweep_dir / tracking.PARENT_FILE).write_text(run.info.run_id)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        from . import tracking

        marker = Path(config.hydra.sweep.dir) / tracking.PARENT_FILE
        if not marker.exists():
            return
        mlflow_client = tracking.client(tracking.tracking_uri(config.tracking.uri))
        parent = marker.read_text().strip()
        run = mlflow_client.get_run(parent)
        children = mlflow_client.search_runs(
            [run.info.experiment_id], filter_string=f"tags.mlflow.parentRunId = '{parent}'"
        )
        failed = [c for c in children if c.info.status != "FINISHED"]
        mlflow_client.set_tag(parent, "jobs", str(len(children)))
        mlflow_client.set_tag(parent, "jobs_not_finished", str(len(failed)))
        mlflow_client.set_terminated(parent, "FAILED" if failed or not children else "FINISHED")
