"""The tuned values shipped in presets/ are what the command beside them makes, to the bit."""

from __future__ import annotations

import shlex

import pytest
import yaml
from test_pipeline import pipeline

from pipeline.controllers import SHIPPED_DIR


def shipped_command(path) -> list[str]:
    """The overrides of the ``python -m pipeline ...`` command named in the file's comment lines."""
    for line in path.read_text().splitlines():
        if line.startswith("#") and "python -m pipeline" in line:
            return shlex.split(line.split("python -m pipeline", 1)[1])
    raise AssertionError(f"{path.name} names no command")


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(p.name for p in SHIPPED_DIR.glob("*.yaml")))
def test_the_shipped_values_are_what_their_command_makes(tmp_path, name):
    path = SHIPPED_DIR / name
    command = shipped_command(path)
    assert command[:1] == ["task=tune"]
    done = pipeline(tmp_path, *command)
    assert done.returncode == 0, done.stderr[-3000:]
    made = yaml.safe_load((tmp_path / "run" / "tuned_theta.yaml").read_text())
    assert made == yaml.safe_load(path.read_text())  # floats as repr: bit for bit
