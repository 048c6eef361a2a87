"""The sweeper: Hydra's basic one, checking before launch that every value of the sweep composes.

Hydra's basic sweeper composes every job's config before it launches any (0.14 s each here, 10 s of an
``experiment=paper`` of 72 jobs) and each job composes its own again.  An option that does not compose
fails with any job that names it, so checking one job per new value finds the same errors up front;
the jobs compose their own configs as before.  On a terminal a bar counts the jobs ended.  A sweep that
fails here, or whose job fails, ends its parent run FAILED.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper


def covering_jobs(batch: Sequence[Sequence[str]]) -> list[Sequence[str]]:
    """The jobs of ``batch`` (each a list of overrides) that hold an override no job before them holds."""
    seen, covering = set(), []
    for overrides in batch:
        if not seen.issuperset(overrides):
            covering.append(overrides)
            seen.update(overrides)
    return covering


class CoveringSweeper(BasicSweeper):
    def validate_batch_is_legal(self, batch: Sequence[Sequence[str]]) -> None:
        super().validate_batch_is_legal(covering_jobs(batch))

    def sweep(self, arguments: list[str]) -> Any:
        from pipeline.callbacks import SIZE_FILE
        from pipeline.progress import watch_sweep

        sweep_dir = Path(self.config.hydra.sweep.dir)
        size = sweep_dir / SIZE_FILE
        try:
            with watch_sweep(sweep_dir, int(size.read_text()) if size.exists() else None):
                return super().sweep(arguments)
        except BaseException as error:  # a value that does not compose, or a job that failed
            from pipeline.callbacks import ParentRun

            ParentRun.fail(self.config, error)  # Hydra calls no on_multirun_end then: not left RUNNING
            raise
