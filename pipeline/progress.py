"""Progress on stderr, on a terminal only (tqdm): a log, a pipe or a test's captured output stays clean.

Bars for tuning (iterations x runs), suites (arenas), sweeps (jobs ended, failures) and the report (tables),
and a counter of the kernels numba compiles: once per machine, since they are cached on disk.
"""

from __future__ import annotations

import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

from numba.core import event
from tqdm import tqdm

COMPILING = "compiling kernels, once per machine (numba caches them; 1-2 min in all)"
ENDED_FILE = ".jobs_ended"  # in a sweep's folder: a line per job that ended, its exit status


def on_terminal() -> bool:
    return sys.stderr.isatty()


def bar(total: int | None, what: str, unit: str = "it") -> tqdm:
    """A bar of ``total`` steps (None: a counter) on stderr; a silent stand-in when stderr is not a terminal."""
    return tqdm(total=total, desc=what, unit=unit, leave=False, file=sys.stderr, disable=not on_terminal())


class _CompileCounter(event.Listener):
    """A numba event listener: a counter of the kernels compiled (cache misses; a kernel's callees within)."""

    def __init__(self):
        self.depth, self.kernels, self.started, self.counter = 0, 0, None, None

    def on_start(self, event) -> None:
        if self.depth == 0 and self.counter is None:
            self.started, self.counter = time.perf_counter(), bar(None, COMPILING, unit=" kernels")
        self.depth += 1

    def on_end(self, event) -> None:
        self.depth -= 1
        if self.depth == 0:
            self.kernels += 1
            self.counter.update(1)

    def close(self) -> None:
        if self.counter is not None:
            self.counter.close()
            seconds = time.perf_counter() - self.started
            kernels = f"{self.kernels} kernel{'s' * (self.kernels != 1)}"
            print(f"compiled {kernels} in {seconds:.0f} s; cached for the next jobs", file=sys.stderr)


@contextmanager
def compiling():
    """Within: the kernels numba compiles are counted on a terminal, and a line says when they are done."""
    if not on_terminal():
        yield
        return
    counter = _CompileCounter()
    with event.install_listener("numba:compile", counter):
        try:
            yield
        finally:
            counter.close()


def job_ended(sweep_dir: Path | None, status: int) -> None:
    """Note in a sweep's folder that one of its jobs ended with ``status`` (0: finished), for :func:`watch_sweep`."""
    if sweep_dir is not None and sweep_dir.is_dir():
        with open(sweep_dir / ENDED_FILE, "a") as ended:  # one short append: whole even when jobs end together
            ended.write(f"{status}\n")


@contextmanager
def watch_sweep(sweep_dir: Path, size: int | None):
    """Within: a bar of the sweep's jobs ended (its jobs run in other processes), with the failures among them."""
    (sweep_dir / ENDED_FILE).unlink(missing_ok=True)  # a sweep run again in the same folder counts afresh
    if not on_terminal():
        yield
        return
    jobs, stop = bar(size, "sweep", unit=" jobs"), threading.Event()

    def poll() -> None:
        while not stop.wait(0.5):
            path = sweep_dir / ENDED_FILE
            ended = path.read_text().split() if path.exists() else []
            jobs.set_postfix(failed=sum(s != "0" for s in ended), refresh=False)
            jobs.update(len(ended) - jobs.n)

    watcher = threading.Thread(target=poll, daemon=True)
    watcher.start()
    try:
        yield
    finally:
        stop.set()
        watcher.join()
        jobs.close()
