"""``python -m pipeline`` (or any function) in a child forked from the test's process.

The child starts with this process's imports done: a new interpreter spends 3-4 s of a short job on MLflow,
Hydra, numba's kernels and the lab's modules.  It is a process of its own, its session's leader (killed, it
dies whole), in the project's folder, with its own environment, argv, signal handlers and standard streams
(into files); it holds none of this process's database connections.  So jobs started side by side are
processes side by side, as from a shell.
"""

from __future__ import annotations

import os
import runpy
import signal
import subprocess
import sys
import time
import traceback
import warnings
from pathlib import Path

from hydra.core.global_hydra import GlobalHydra

import pipeline.__main__  # noqa: F401 - imported here once, not by each child
import pipeline.jobs  # noqa: F401
import pipeline.report  # noqa: F401

ROOT = Path(__file__).parents[1]


def start(target, out: Path, err: Path, env: dict | None = None, pythonpath: str | None = None) -> int:
    """Fork a child that runs ``target()`` with ``env`` added to this process's environment (``pythonpath`` first
    on its path), stdout and stderr into the files ``out`` and ``err``, and exits with its status; its pid."""
    pid = os.fork()
    if pid:
        return pid
    code = 1
    try:
        os.setsid()
        os.chdir(ROOT)
        for fd, path in ((1, out), (2, err)):
            os.dup2(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644), fd)
        sys.stdout, sys.stderr = open(1, "w", closefd=False), open(2, "w", closefd=False)
        signal.signal(signal.SIGINT, signal.default_int_handler)  # as a new interpreter has them
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        os.environ.update(env or {})
        if pythonpath:  # for this interpreter, and for the new ones a sweep's launcher starts
            sys.path.insert(0, pythonpath)
            os.environ["PYTHONPATH"] = os.pathsep.join([pythonpath, os.environ.get("PYTHONPATH", "")])
        forget_connections()
        target()
        code = 0
    except SystemExit as stop:
        code = stop.code if isinstance(stop.code, int) else int(stop.code is not None)
    except BaseException:  # noqa: BLE001 - the child reports what ended it and exits, whatever it was
        traceback.print_exc()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


def forget_connections() -> None:
    """Drop (without closing) the database connections MLflow's stores of this process hold: SQLite's must not
    be used across a fork, and the parent still holds them."""
    from mlflow.store.tracking.sqlalchemy_store import SqlAlchemyStore

    for engine in SqlAlchemyStore._engine_map.values():
        engine.dispose(close=False)
    SqlAlchemyStore._engine_map.clear()


def entry_point(args) -> None:
    """What ``python -m pipeline ARGS`` runs."""
    sys.argv = ["pipeline", *args]
    warnings.filterwarnings("ignore", category=RuntimeWarning, module="runpy")  # pipeline.__main__ imported
    GlobalHydra.instance().clear()  # a test of this process may have composed a config
    runpy.run_module("pipeline", run_name="__main__", alter_sys=True)


def forked(args, env: dict, out: Path, err: Path, pythonpath: str | None = None) -> int:
    """``python -m pipeline ARGS`` started in a child; its pid."""
    return start(lambda: entry_point(args), out, err, env, pythonpath)


class Child:
    """A forked child as the tests use a ``subprocess.Popen``: ``pid``, ``poll``, ``wait``, ``communicate``,
    ``send_signal``, ``returncode``, and ``stdout`` / ``stderr`` to read (whole once it has ended)."""

    def __init__(self, pid: int, out: Path, err: Path, what):
        self.pid, self.what, self.returncode = pid, what, None
        self.stdout, self.stderr = open(out), open(err)

    def poll(self) -> int | None:
        if self.returncode is None:
            reaped, status = os.waitpid(self.pid, os.WNOHANG)
            if reaped:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        deadline = None if timeout is None else time.time() + timeout
        while self.poll() is None:
            if deadline is not None and time.time() > deadline:
                raise subprocess.TimeoutExpired(self.what, timeout)
            time.sleep(0.01)
        return self.returncode

    def communicate(self, timeout: float | None = None) -> tuple[str, str]:
        self.wait(timeout)
        return self.stdout.read(), self.stderr.read()

    def send_signal(self, signum: int) -> None:
        if self.returncode is None:
            os.kill(self.pid, signum)


def streams(folder: Path) -> tuple[Path, Path]:
    """Two new files in ``folder`` for a child's stdout and stderr."""
    folder.mkdir(parents=True, exist_ok=True)
    stamp = f"{os.getpid()}-{time.monotonic_ns()}"
    out, err = folder / f"stdout.{stamp}", folder / f"stderr.{stamp}"
    out.touch(), err.touch()  # there before the child opens them: the parent reads them from the start
    return out, err


def launch(args, env: dict, folder: Path, pythonpath: str | None = None) -> Child:
    """``python -m pipeline ARGS`` started in a child, its streams kept in ``folder``."""
    out, err = streams(folder)
    return Child(forked(args, env, out, err, pythonpath), out, err, ["python", "-m", "pipeline", *args])


def call(function, *args, folder: Path, env: dict | None = None) -> Child:
    """``function(*args)`` started in a child, its streams kept in ``folder``."""
    out, err = streams(folder)
    return Child(start(lambda: function(*args), out, err, env), out, err, [function.__name__, *map(str, args)])


def run(args, env: dict, folder: Path, timeout_s: float = 600, pythonpath: str | None = None):
    """``python -m pipeline ARGS`` in a child, to its end: a CompletedProcess (text)."""
    child = launch(args, env, folder, pythonpath)
    try:
        child.wait(timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(child.pid, signal.SIGKILL)
        child.wait()
        raise
    with child.stdout, child.stderr:
        return subprocess.CompletedProcess(args, child.returncode, child.stdout.read(), child.stderr.read())
