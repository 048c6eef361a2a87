"""Where a job is: each phase it enters, one line a phase, appended to the file ``$PIPELINE_PHASES`` names.

Off unless that variable is set.  The crash tests read it to kill a job inside a chosen phase, and it tells
a user where a job that died was.  A line is ``<unix time, s> <phase>``, written in one ``write``.
"""

from __future__ import annotations

import os
import time

PHASES = (
    "compose",  # Hydra composes the config
    "store",  # an SQLite store is made or repaired (under its lock)
    "job",  # the job's settings checked, its run looked up or begun
    "tuning",  # a tuner's seed runs (its checkpoints written as it goes)
    "episodes",  # the episodes or the suite
    "artifacts",  # a file goes to the store
    "gif",  # the episode's GIF is drawn
    "report",  # task=report reads the store and writes the report
    "sweep_end",  # a sweep's parent run is closed
)


def enter(phase: str) -> None:
    """Note that the process enters ``phase`` (one of :data:`PHASES`)."""
    path = os.environ.get("PIPELINE_PHASES")
    if not path:
        return
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, f"{time.time():.6f} {phase}\n".encode())
    finally:
        os.close(fd)
