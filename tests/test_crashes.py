"""A job, a sweep and the report, each killed (SIGKILL) at seeded random moments of each of their phases.

After each kill the same command must succeed, leave no run RUNNING and no artifact in the store that is
not the file its job logged, tune to the parameters of an uninterrupted run, and the report built then
must equal the one built without the crash.  The harness is tests/crashes.py.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from crashes import Plan, attempt, check_store, durations, phases_of, summary
from test_experiments import TINY
from test_pipeline import runs

JOB = ("env=walls", "controller=fwdo", "sim=kinematic", "tuning.checkpoint_every=1", "animation=true", "figures=false")
JOB_PHASES = ("compose", "store", "job", "tuning", "episodes", "artifacts", "gif")
SWEEP = ("-m", "experiment=table6", "env=walls", "controller=fwdo", *TINY, "hydra/launcher=basic")  # one job: it tunes
SWEEP_PHASES = ("job", "tuning", "episodes", "sweep_end")
REPORT = ("task=report",)
REPORT_PHASES = ("report", "artifacts")
RUN_ID = re.compile(rb"\b[0-9a-f]{32}\b")


def reference(folder: Path, overrides) -> tuple[dict[str, float], object]:
    """An uninterrupted run of the command in ``folder``: how long each phase took, and its last FINISHED run."""
    done = attempt(folder, overrides, 0)
    assert done.returncode == 0, done.stderr[-2000:]
    took = durations(phases_of(folder / "phases.txt.0"), done.ended_s)
    return took, [r for r in runs(f"sqlite:///{folder / 'mlflow.db'}") if r.info.status == "FINISHED"][-1]


def outcome(run) -> dict:
    """What a run found: its episodes' metrics and the parameters it drove with (a run that reuses a tuning
    has no tuning metrics of its own)."""
    params = {k: v for k, v in run.data.params.items() if k.startswith("theta.")}
    return {**{k: v for k, v in run.data.metrics.items() if not k.startswith("tune_")}, **params}


def killed_then_again(folder: Path, overrides, kill) -> tuple[object, list[str]]:
    """One trial: the command killed as ``kill`` says, then run again; (the kill, faults found)."""
    killed = attempt(folder, overrides, 0, kill)
    again = attempt(folder, overrides, 1)
    faults = []
    if again.returncode != 0:
        lines = again.stderr.strip().splitlines()[-1:]
        faults.append(f"killed in {killed.killed_in}, the same command then failed: {lines}")
    return killed, faults + check_store(folder)


def job_trials(tmp_path, per_phase: int, phases, seed: int) -> tuple[list, list[str]]:
    took, whole = reference(tmp_path / "reference", JOB)
    plan = Plan.drawn(took, phases, per_phase, seed)
    kills, faults = [], []
    for k, kill in enumerate(plan.kills):
        folder = tmp_path / f"trial{k}"
        killed, found = killed_then_again(folder, JOB, kill)
        finished = [r for r in runs(f"sqlite:///{folder / 'mlflow.db'}") if r.info.status == "FINISHED"]
        if not finished or outcome(finished[-1]) != outcome(whole):
            diff = {k for k in outcome(whole) if outcome(finished[-1]).get(k) != outcome(whole)[k]} if finished else {}
            found.append(f"killed in {killed.killed_in}: the next run differs from an uninterrupted one in {diff}")
        kills.append(killed)
        faults += found
    return kills, faults


def test_a_job_killed_while_it_tunes_logs_or_draws_is_rerun_whole(tmp_path):
    kills, faults = job_trials(tmp_path, 1, ("tuning", "artifacts", "gif"), seed=1)
    assert not faults, summary(kills, faults)


@pytest.mark.slow
class TestTheJobKilledInEveryPhase:
    def test_four_kills_in_each_phase_of_a_job(self, tmp_path):
        kills, faults = job_trials(tmp_path, 4, JOB_PHASES, seed=44)
        print(summary(kills, faults))
        assert len(kills) == 28 and not faults, summary(kills, faults)


def report_files(folder: Path) -> dict[str, bytes]:
    """The report's files, with the store's path and the run ids in them made neutral (a table names the run
    of each cell)."""
    out = folder / "report"
    return {
        p.name: RUN_ID.sub(b"<run>", p.read_bytes().replace(str(folder).encode(), b"<trial>"))
        for p in sorted(out.iterdir())
        if p.name not in ("tracking.jsonl", "tracking.synced")
    }


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """An uninterrupted sweep and its report: the phases' durations and the report's files."""
    folder = tmp_path_factory.mktemp("swept")
    took_sweep, _ = reference(folder, SWEEP)
    done = attempt(folder, REPORT, 2)
    assert done.returncode == 0, done.stderr[-2000:]
    took_report = durations(phases_of(folder / "phases.txt.2"), done.ended_s)
    return folder, took_sweep, took_report, report_files(folder)


@pytest.mark.slow
class TestTheSweepAndTheReportKilled:
    def test_a_sweep_killed_in_each_phase_is_rerun_and_its_report_is_the_same(self, tmp_path, swept):
        _, took, _, whole_report = swept
        kills, faults = [], []
        for k, kill in enumerate(Plan.drawn(took, SWEEP_PHASES, 3, seed=45).kills):
            folder = tmp_path / f"trial{k}"
            killed, found = killed_then_again(folder, SWEEP, kill)
            report = attempt(folder, REPORT, 2)
            if report.returncode != 0 or report_files(folder) != whole_report:
                found.append(f"killed in {killed.killed_in}: the report then differs from the one without a crash")
            kills.append(killed)
            faults += found
        print(summary(kills, faults))
        assert len(kills) == 12 and not faults, summary(kills, faults)

    def test_the_report_killed_in_each_phase_is_rebuilt_the_same(self, tmp_path, swept):
        base, _, took, whole_report = swept
        kills, faults = [], []
        for k, kill in enumerate(Plan.drawn(took, REPORT_PHASES, 5, seed=46).kills):
            folder = tmp_path / f"trial{k}"
            folder.mkdir()
            shutil.copy(base / "mlflow.db", folder / "mlflow.db")  # its artifacts stay where they were
            killed, found = killed_then_again(folder, REPORT, kill)
            if report_files(folder) != whole_report:
                found.append(f"killed in {killed.killed_in}: the report differs from the one without a crash")
            kills.append(killed)
            faults += found
        print(summary(kills, faults))
        assert len(kills) == 10 and not faults, summary(kills, faults)
