"""The controller group on the Gymnasium env, and a Gymnasium-side policy as a pipeline controller."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from test_pipeline import pipeline, runs

from pipeline.errors import ConfigError
from pipeline.gym import controller_policy
from sim import run_episode

ID = "sim.gym:KheperaNav-v0"


@pytest.mark.parametrize("name", ["fwdo_paper", "dwa", "expert", "fusion_wdo"])
def test_a_controller_of_the_group_acts_on_the_envs_observations(name):
    """Its actions through the env drive the poses of its lab episode (the T1-SFLS, a baseline, one that
    reads the map, the shipped navigator)."""
    probe = gym.make(ID, arena="obstacles")
    limits = controller_policy(name, probe).wheel_limits_cm_s
    env = gym.make(ID, arena="obstacles", wheel_limits_cm_s=limits)
    policy = controller_policy(name, env)
    obs, _ = env.reset(seed=0)
    poses, done = [obs["pose"]], False
    while not done:
        obs, _, terminated, truncated, _ = env.step(policy(obs))
        poses.append(obs["pose"])
        done = terminated or truncated
    episode = run_episode(controller_policy(name, env).policy, env.unwrapped.arena)
    assert np.array_equal(np.array(poses), episode.trajectory[["x", "y", "heading"]].to_numpy())


def test_a_controller_tuned_in_a_job_needs_its_parameters():
    env = gym.make(ID, arena="walls")
    with pytest.raises(ConfigError, match="fwdo' is tuned in a job"):
        controller_policy("fwdo", env)
    with pytest.raises(ConfigError, match="controller=nothing"):
        controller_policy("nothing", env)
    with pytest.raises(ConfigError, match="reads the map"):
        controller_policy(
            "expert", gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", level="dense")
        )


@pytest.mark.slow
def test_a_gymnasium_policy_runs_as_a_pipeline_controller(tmp_path):
    """controller=gym_policy: sim.gym.toward_goal named by _target_, driven by a job into MLflow."""
    done = pipeline(tmp_path, "env=walls", "controller=gym_policy", "sim=kinematic", "figures=false")
    assert done.returncode == 0, done.stderr[-2000:]
    (run,) = runs(f"sqlite:///{tmp_path / 'mlflow.db'}")
    assert run.info.status == "FINISHED" and run.data.metrics["reached"] == 1.0
    bad = pipeline(tmp_path, "env=walls", "controller=gym_policy", "controller.acts._target_=nowhere.fn")
    assert bad.returncode == 2 and bad.stderr.strip().splitlines() == [
        "error: controller 'gym_policy': acts._target_=nowhere.fn: "
        "cannot import it (ModuleNotFoundError: No module named 'nowhere')"
    ]


def test_the_readmes_gymnasium_snippet_runs_as_written():
    import re
    from pathlib import Path

    readme = (Path(__file__).parents[1] / "README.md").read_text()
    section = readme.split("## Gymnasium\n", 1)[1]
    (code,) = re.findall(r"```python\n(.*?)```", section.split("\n## ", 1)[0], re.S)
    scope: dict = {}
    exec(compile(code, "README.md", "exec"), scope)
    assert scope["envs"].num_envs == 400 and scope["action"].shape == (2,)
    assert scope["env"].observation_space.contains(scope["obs"])
