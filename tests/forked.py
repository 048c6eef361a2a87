"""``python -m pipeline`` from its entry point in a child forked from the test's process.

The child starts with this process's imports done: a new interpreter spends 3-4 s of a short job on MLflow,
Hydra, numba's kernels and the lab's modules.  It is a process of its own, its session's leader (killed, it
dies whole), in the project's folder, with its own environment, argv and standard streams; what it prints
goes to files.  Tests of signals, of jobs running side by side and of a new interpreter's first steps
start real ones (``test_pipeline.launch``).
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


def forked(args, env: dict, out: Path, err: Path, pythonpath: str | None = None) -> int:
    """Start ``python -m pipeline ARGS`` with ``env`` added to this process's environment (and ``pythonpath``
    first on its path), its stdout and stderr into the files ``out`` and ``err``; its pid."""
    pid = os.fork()
    if pid:
        return pid
    code = 1
    try:
        os.setsid()
        os.chdir(ROOT)
        for fd, path in ((1, out), (2, err)):
            os.dup2(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644), fd)
        sys.stdout, sys.stderr = open(1, "w", closefd=False), open(2, "w", closefd=False)
        os.environ.update(env)
        if pythonpath:  # for this interpreter, and for the new ones a sweep's launcher starts
            sys.path.insert(0, pythonpath)
            os.environ["PYTHONPATH"] = os.pathsep.join([pythonpath, os.environ.get("PYTHONPATH", "")])
        forget_connections()
        sys.argv = ["pipeline", *args]
        warnings.filterwarnings("ignore", category=RuntimeWarning, module="runpy")  # pipeline.__main__ imported
        GlobalHydra.instance().clear()  # a test of this process may have composed a config
        runpy.run_module("pipeline", run_name="__main__", alter_sys=True)  # what python -m pipeline runs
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


def run(args, env: dict, folder: Path, timeout_s: float = 600, pythonpath: str | None = None):
    """``python -m pipeline ARGS`` forked, to its end: a CompletedProcess (text), its streams kept in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    stamp = f"{os.getpid()}-{time.monotonic_ns()}"
    out, err = folder / f"stdout.{stamp}", folder / f"stderr.{stamp}"
    pid = forked(args, env, out, err, pythonpath)
    deadline = time.time() + timeout_s
    while not (reaped := os.waitpid(pid, os.WNOHANG))[0]:
        if time.time() > deadline:
            os.killpg(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            raise subprocess.TimeoutExpired(["python", "-m", "pipeline", *args], timeout_s)
        time.sleep(0.01)
    code = os.waitstatus_to_exitcode(reaped[1])
    return subprocess.CompletedProcess(args, code, out.read_text(), err.read_text())
