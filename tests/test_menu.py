"""``python -m pipeline --help``: the menu lists every task, option and level, and nothing internal."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from pipeline.config import Task
from sim.levels import LEVELS

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"


@pytest.fixture(scope="module")
def help_text():
    done = subprocess.run([sys.executable, "-m", "pipeline", "--help"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


def rows(text: str, heading: str) -> dict[str, str]:
    """The ``name  text`` rows under the section starting with ``heading``, by name."""
    block = text.split(f"\n{heading}", 1)[1].split("\n\n", 1)[0]
    return {
        line.split()[0]: line.strip() for line in block.splitlines()[1:] if line.startswith("  ") and line[2] != " "
    }


def test_help_lists_every_task_with_a_line_on_what_it_does(help_text):
    tasks = rows(help_text, "Tasks")
    assert set(tasks) == {t.value for t in Task}
    assert all(len(line.split()) > 4 for line in tasks.values())


def test_help_lists_every_experiment_and_controller_and_level_and_nothing_internal(help_text):
    experiments = {p.stem for p in (CONF / "experiment").glob("[!_]*.yaml")}
    assert set(rows(help_text, "Experiments")) == experiments
    assert "Table 6 (Figs 8, 9)" in rows(help_text, "Experiments")["table6"]  # what it reproduces
    controllers = rows(help_text, "Controllers")
    for path in (CONF / "controller").glob("*.yaml"):
        assert yaml.safe_load(path.read_text())["label"] in controllers[path.stem]
    assert set(rows(help_text, "Arenas")) == {p.stem for p in (CONF / "env").glob("*.yaml")}
    levels = help_text.split("\nLevels", 1)[1].split("\n\n", 1)[0]
    tuned = levels.split("never tuned on")[0].split("tuned on")[1]
    never = levels.split("never tuned on")[1]
    assert [n.strip() for n in tuned.split(",")] == [n for n, level in LEVELS.items() if level.trained]
    assert [n.strip() for n in never.split(",")] == [n for n, level in LEVELS.items() if not level.trained]
    for internal in ("schema/", "_on_every_core", "maps:", "hydra/", "_target_"):
        assert internal not in help_text
    assert "--cfg job" in help_text and help_text.count("python -m pipeline ") >= 4  # usage and 3 examples


def test_the_full_config_is_one_flag_away():
    done = subprocess.run([sys.executable, "-m", "pipeline", "--cfg", "job"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert yaml.safe_load(done.stdout)["tuning"]["max_iter"] > 0
