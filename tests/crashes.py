"""The crash harness: run a command, SIGKILL it at a random moment of a chosen phase, run it again, check.

A job notes each phase it enters in the file ``$PIPELINE_PHASES`` names (``pipeline.phases``).  A trial
waits for its phase to begin, sleeps a seeded random part of the time that phase took in an uninterrupted
run, and kills the process group.  Each command runs in a child forked from the test's process, from the
entry point of ``python -m pipeline``: a new interpreter would spend most of a short job on its imports.
Then the same command must succeed, and :func:`check_store` must find
no run left RUNNING and no artifact in the store that differs from the file its job logged.
"""

from __future__ import annotations

import os
import signal
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
from forked import forked
from mlflow.tracking import MlflowClient
from test_pipeline import runs

PHASE_FILE = "phases.txt"


@dataclass(frozen=True)
class Attempt:
    returncode: int
    killed_in: str | None  # the phase the process was in when killed; None: it ran to its end
    ended_s: float  # unix time
    stdout: str = ""
    stderr: str = ""


def arguments(folder: Path, overrides, attempt: int) -> list[str]:
    """The arguments of a trial's command in ``folder``: its store, checkpoints and sweep there, a job folder per
    attempt."""
    dirs = [
        f"hydra.run.dir={folder / 'jobs' / f'a{attempt}'}",
        f"hydra.sweep.dir={folder / 'sweep'}",
        f"checkpoints={folder / 'checkpoints'}",
        f"report.out_dir={folder / 'report'}",
    ]
    return [*overrides, *dirs]


def phases_of(path: Path) -> list[tuple[float, str]]:
    """The phases a process entered: (unix time s, phase), in order."""
    if not path.exists():
        return []
    return [(float(t), name) for t, name in (line.split() for line in path.read_text().splitlines())]


def durations(trace: list[tuple[float, str]], end_s: float) -> dict[str, float]:
    """How long each phase lasted in a trace, summed over its entries (a phase lasts until the next begins)."""
    took: dict[str, float] = {}
    for (t, name), (t_next, _) in zip(trace, trace[1:] + [(end_s, "")]):
        took[name] = took.get(name, 0.0) + (t_next - t)
    return took


def attempt(folder: Path, overrides, number: int, kill: tuple[str, float] | None = None, timeout_s=600) -> Attempt:
    """Run the trial's command once; with ``kill`` = (phase, delay s), SIGKILL it that long after it enters the
    phase (if it ends first, it was not killed)."""
    folder.mkdir(parents=True, exist_ok=True)
    trace, out, err = (folder / f"{name}.{number}" for name in (PHASE_FILE, "stdout", "stderr"))
    env = {"MLFLOW_TRACKING_URI": f"sqlite:///{folder / 'mlflow.db'}", "PIPELINE_PHASES": str(trace)}
    pid = forked(arguments(folder, overrides, number), env, out, err)
    deadline = time.time() + timeout_s
    status: list[int] = []  # the child's wait status, once reaped

    def running() -> bool:
        if not status:
            reaped, code = os.waitpid(pid, os.WNOHANG)
            if reaped:
                status.append(code)
        return not status

    killed_in = None
    if kill is not None:
        phase, delay_s = kill
        while running() and phase not in (name for _, name in phases_of(trace)):
            assert time.time() < deadline, f"{phase} did not begin"
            time.sleep(0.002)
        time.sleep(delay_s)
        if running():
            os.killpg(pid, signal.SIGKILL)
            killed_in = phases_of(trace)[-1][1]
    while running():
        assert time.time() < deadline, "the command did not end"
        time.sleep(0.005)
    return Attempt(os.waitstatus_to_exitcode(status[0]), killed_in, time.time(), out.read_text(), err.read_text())


@dataclass
class Plan:
    """The kills of one scenario: which phase each lands in and how far into it (seeded)."""

    phases: dict[str, float]  # phase -> its duration s in the uninterrupted run
    kills: list[tuple[str, float]] = field(default_factory=list)

    @classmethod
    def drawn(cls, took: dict[str, float], phases, per_phase: int, seed: int) -> "Plan":
        rng = np.random.default_rng(seed)
        kills = [(p, float(rng.uniform(0.0, took[p]))) for p in phases for _ in range(per_phase)]
        return cls({p: took[p] for p in phases}, kills)


def check_store(folder: Path) -> list[str]:
    """What is wrong in a trial's store after its last command: runs left RUNNING, and artifacts listed there
    that differ from (or have no) the file the job's journal logged."""
    uri = f"sqlite:///{folder / 'mlflow.db'}"
    faults = [f"run {r.info.run_id} ({r.info.run_name}) left RUNNING" for r in runs(uri) if r.info.status == "RUNNING"]
    logged = journals(folder)
    client = MlflowClient(uri)
    for run in runs(uri):
        source = logged.get(run.info.run_id)
        for path in listed(client, run.info.run_id):
            if source is None:
                continue  # its folder was reused by a later job (the report's): nothing to compare with
            local = source.get(path)
            stored = Path(urlparse(run.info.artifact_uri).path) / path  # the trials' stores keep artifacts in files
            if local is None or local.read_bytes() != stored.read_bytes():
                faults.append(f"run {run.info.run_id} lists {path}, which is not the file its job logged")
    return faults


def journals(folder: Path) -> dict[str, dict[str, Path]]:
    """run id -> {artifact path in the store: the job folder's file}, from every journal under ``folder``."""
    import json

    found = {}
    for journal in folder.rglob("tracking.jsonl"):
        entries = [json.loads(line) for line in journal.read_text().splitlines() if line.strip()]
        files = {}
        for entry in entries[1:]:
            if entry["op"] == "artifact":
                stored = Path(entry["artifact_path"] or "") / Path(entry["path"]).name
                files[stored.as_posix()] = journal.parent / entry["path"]
        found[entries[0]["run_id"]] = files
    return found


def listed(client, run_id: str, path: str | None = None) -> list[str]:
    """Every file a run's artifacts list, recursively."""
    out = []
    for item in client.list_artifacts(run_id, path):
        out += listed(client, run_id, item.path) if item.is_dir else [item.path]
    return out


def summary(kills: list[Attempt], faults: list[str]) -> str:
    """One line per phase: kills landed there (by the phase the process was in), and the faults found."""
    landed = Counter(a.killed_in or "ended first" for a in kills)
    lines = [f"  {phase:12s} {n:3d} kills" for phase, n in sorted(landed.items())]
    return "\n".join([f"{len(kills)} kills, {len(faults)} faults", *lines, *faults])
