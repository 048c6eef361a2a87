"""``sim.dt_s`` reaches every controller: each drives at the step it is given, or refuses it in one line."""

from __future__ import annotations

import pytest
from test_configs import composed, options
from test_pipeline import pipeline, runs

from pipeline.config import load
from pipeline.errors import ConfigError
from sim import parse_arena

OPEN = parse_arena(
    {
        "name": "open",
        "arena": {"width": 220, "height": 160},
        "start": {"x": 30, "y": 80, "heading_deg": 20},
        "goal": {"x": 190, "y": 80, "radius": 5},
        "obstacles": [{"type": "circle", "x": 110, "y": 120, "r": 8}],
        "max_time_s": 60,
    }
)


# the step-counted thresholds of the controllers' policies, and the seconds they stand for
IN_SECONDS = {
    "apf": {"window": 3.0, "escape": 4.0},
    "bug2": {"min_follow": 0.5},
    "tangentbug": {"min_follow": 3.0, "worse_steps": 0.5},
    "dwa": {"window": 3.0, "escape": 3.0},
}


def drive(name: str, dt_s: float):
    """The controller ``name`` built from its file (its start values when it tunes) and one kinematic episode of
    it on OPEN at steps of ``dt_s``; or the ConfigError it refuses the step with."""
    conf = load(composed(f"controller={name}", "sim=kinematic", f"sim.dt_s={dt_s}"))
    c = conf.controller
    try:
        c.check_step(dt_s)
    except ConfigError as error:
        return error
    theta = c.search_space(conf.tuning)[0] if getattr(c, "tuned", False) else None
    policy = c.policy(OPEN, theta, dt_s)
    return policy, conf.sim.episode(policy, OPEN, seed=0, start=None, sensors=conf.sensor_model())


@pytest.mark.parametrize("dt_s", [0.05, 0.2])
@pytest.mark.slow
def test_every_controller_drives_at_the_step_it_is_given_or_refuses_it(dt_s):
    refused = set()
    for name in options("controller"):
        result = drive(name, dt_s)
        if isinstance(result, ConfigError):
            assert f"controller {name!r} runs at sim.dt_s = 0.1 only" in str(result) and "\n" not in str(result)
            refused.add(name)
            continue
        policy, episode = result
        assert episode.metrics["reached"] == 1, (name, episode.metrics)
        steps = episode.metrics["time_s"] / dt_s
        assert abs(steps - round(steps)) < 1e-6, name  # the episode counts steps of dt_s
        for field, seconds in IN_SECONDS.get(name, {}).items():  # their thresholds in seconds, counted in steps
            assert getattr(policy.params, field) == round(seconds / dt_s), (name, field)
    assert refused == {n for n in options("controller") if n.startswith("fusion")}


def test_dwa_takes_its_acceleration_window_from_the_step():
    _, slow = drive("dwa", 0.05)
    policy, _ = drive("dwa", 0.2)
    assert policy.params.dt == 0.2 and policy.params.dv == pytest.approx(40.0 * 0.2)
    assert slow.metrics["reached"] == 1


@pytest.mark.slow
def test_a_job_at_a_step_its_controller_refuses_fails_in_one_line_before_any_run(tmp_path):
    done = pipeline(tmp_path, "controller=fusion", "sim=kinematic", "sim.dt_s=0.05")
    assert done.returncode != 0
    last = done.stderr.strip().splitlines()[-1]
    assert "controller 'fusion' runs at sim.dt_s = 0.1 only" in last and "Traceback" not in done.stderr
    assert runs(f"sqlite:///{tmp_path / 'mlflow.db'}") == []
