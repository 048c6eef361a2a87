"""Progress: on a terminal only, counting what the config names (tuning, compiling, sweeps)."""

from __future__ import annotations

import fcntl
import io
import os
import pty
import re
import struct
import subprocess
import sys
import termios
import threading

import numba
import pytest
from servers import empty_store
from test_pipeline import ROOT, TINY

from pipeline import progress


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_bar_is_off_when_stderr_is_not_a_terminal(monkeypatch):
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    with progress.bar(3, "nothing shown") as off:
        off.update(3)
        assert off.disable
    assert sys.stderr.getvalue() == ""
    monkeypatch.setattr(sys, "stderr", FakeTerminal())
    with progress.bar(3, "shown") as on:
        on.update(3)
        assert not on.disable
    assert "shown" in sys.stderr.getvalue()


def test_the_compile_counter_counts_each_kernel_compiled_and_says_so_once(monkeypatch):
    monkeypatch.setattr(sys, "stderr", FakeTerminal())

    @numba.njit
    def caller(x):
        return callee(x) + 1.0

    @numba.njit
    def callee(x):
        return 2.0 * x

    with progress.compiling():
        caller(1.0)  # its callee compiles within it: one kernel
        caller(1.0)  # compiled already: nothing
        callee(1)  # a new signature: a second
    said = sys.stderr.getvalue()
    assert progress.COMPILING in said and said.count("compiled 2 kernels in ") == 1
    monkeypatch.setattr(sys, "stderr", FakeTerminal())
    with progress.compiling():
        caller(2.0)
    assert sys.stderr.getvalue() == ""  # nothing compiled: nothing said


def test_the_sweep_bar_counts_the_jobs_ended_and_the_failures_among_them(tmp_path, monkeypatch):
    monkeypatch.setattr(sys, "stderr", FakeTerminal())
    (tmp_path / progress.ENDED_FILE).write_text("0\n0\n")  # an earlier sweep in the same folder
    with progress.watch_sweep(tmp_path, 3):
        for status in (0, 2, 0):
            progress.job_ended(tmp_path, status)
        threading.Event().wait(1.2)
    said = sys.stderr.getvalue()
    assert "3/3" in said and "failed=1" in said and "5/3" not in said


def on_a_terminal(args, uri) -> tuple[str, str]:
    """``python -m pipeline ARGS`` with stderr on a pseudo-terminal of 120 columns: (stdout, what the terminal got)."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
    env = {**os.environ, "MLFLOW_TRACKING_URI": uri}
    job = subprocess.Popen(
        [sys.executable, "-m", "pipeline", *args], cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=slave
    )
    os.close(slave)
    chunks = []

    def read() -> None:
        while True:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the job has closed its end
                return
            if not chunk:
                return
            chunks.append(chunk)

    reader = threading.Thread(target=read)
    reader.start()
    out = job.stdout.read().decode()
    assert job.wait() == 0
    reader.join()
    os.close(master)
    return out, b"".join(chunks).decode(errors="replace").replace("\r", "\n")


@pytest.mark.slow
def test_on_a_terminal_tuning_counts_the_iterations_the_config_names_times_its_runs(tmp_path):
    uri = empty_store(f"sqlite:///{tmp_path / 'mlflow.db'}")
    args = ["env=walls", "controller=fwdo", "sim=kinematic", *TINY, "tuning.max_iter=3", f"hydra.run.dir={tmp_path}"]
    out, terminal = on_a_terminal(args, uri)
    assert "FINISHED" in out and "it/s" not in out  # the bar is on stderr alone
    counts = [(int(n), int(total)) for n, total in re.findall(r"(\d+)/(\d+) \[", terminal)]
    assert "tuning (wdo): 3 iterations x 1 run: " in terminal
    assert {total for _, total in counts} == {3} and max(n for n, _ in counts) == 3
