"""Entry point: ``python -m pipeline [overrides]`` (Hydra 1.3; see docs/pipeline.md)."""

from __future__ import annotations

import io
import signal
import sys
from contextlib import contextmanager, redirect_stdout
from pathlib import Path

import hydra
from omegaconf import DictConfig

from . import phases, progress
from .errors import Terminated
from .schemas import register

register()


def job(cfg: DictConfig):
    """One Hydra job: its context from Hydra, user errors as one line and an exit code (2: config, 3: store)."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    from .config import load
    from .errors import ConfigError, TrackingError
    from .jobs import JobContext, run_job

    hydra_cfg = HydraConfig.get()
    multirun = hydra_cfg.mode == RunMode.MULTIRUN
    conf_dirs = tuple(Path(s.path) for s in hydra_cfg.runtime.config_sources if s.schema == "file")
    context = JobContext(
        sweep_dir=Path(hydra_cfg.sweep.dir) if multirun else None,
        job_num=hydra_cfg.job.num if multirun else None,
        experiment=hydra_cfg.runtime.choices.get("experiment"),
        conf_dirs=conf_dirs,
        output_dir=Path(hydra_cfg.runtime.output_dir),
        overrides=tuple(hydra_cfg.overrides.task),
    )
    status = 1  # what the sweep's progress is told if the job ends otherwise (a crash, Ctrl-C)
    try:
        with whole_block(multirun), progress.compiling():
            summary = run_job(load(cfg), context)
        status = 0
        return summary
    except ConfigError as error:
        status = 2
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
    except TrackingError as error:
        status = 3
        print(f"error: {error}", file=sys.stderr)
        sys.exit(3)
    finally:
        progress.job_ended(context.sweep_dir, status)


@contextmanager
def whole_block(buffered: bool):
    """Within: with ``buffered`` (a sweep's job, beside others), stdout is held and written in one piece at the
    end, so that parallel jobs' lines do not interleave."""
    if not buffered:
        yield
        return
    held = io.StringIO()
    try:
        with redirect_stdout(held):
            yield
    finally:
        sys.stdout.write(held.getvalue())
        sys.stdout.flush()


def terminate(signum, frame):
    """SIGTERM raised in the main thread, so that the job's run ends KILLED and its files are closed."""
    raise Terminated(f"terminated ({signal.Signals(signum).name})")


def cli() -> None:
    """``python -m pipeline``.  Hydra ends a bad override or an unknown option with exit 1, as it ends a job
    that crashed; the first come before any job starts, and are made exit 2 like every config error.  SIGTERM
    ends the job as Ctrl-C does (exit 143): without the handler its run stayed RUNNING until a later job on
    the same host marked it KILLED."""
    started = []
    signal.signal(signal.SIGTERM, terminate)
    phases.enter("compose")

    @hydra.main(config_path="../conf", config_name="config", version_base="1.3")
    def main(cfg: DictConfig):
        started.append(True)
        phases.enter("job")
        return job(cfg)

    try:
        main()
    except Terminated as stop:
        print(f"error: {stop}: the job stopped, its run (if it had begun one) marked KILLED", file=sys.stderr)
        sys.exit(128 + signal.SIGTERM)
    except SystemExit as stop:
        if stop.code == 1 and not started:
            sys.exit(2)
        raise


if __name__ == "__main__":
    cli()
