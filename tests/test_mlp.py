"""The learned baseline: its layout, its compiled step against its NumPy form, a population, its files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sim import benchmark_arenas, load_env, rollout, run_episode
from sim.policies.mlp import INPUT_NAMES, MLPPolicy, mlp_layout, mlp_start, theta_from_yaml, theta_to_yaml

CONF = Path(__file__).parents[1] / "conf"


def test_the_layout_names_every_parameter_once_and_the_label_counts_them():
    for hidden in (1, 8):
        layout = mlp_layout(hidden)
        F = len(INPUT_NAMES)
        assert len(layout.names) == len(set(layout.names)) == hidden * F + hidden + 2 * hidden + 2
        assert layout.output_bias.stop == len(layout.names)
    from pipeline.controllers import MLPController

    assert MLPController(name="m", label="MLP-WDO").label == f"MLP-WDO ({len(mlp_layout(8).names)} parameters)"
    wide = MLPController(name="m", label="MLP-WDO", hidden=16)
    assert wide.label == "MLP-WDO (354 parameters)"
    assert wide.labelled_for("CMA-ES").label == "MLP-CMA-ES (354 parameters)"


def test_the_start_steers_at_the_goal_and_the_weights_are_read_by_name():
    policy = MLPPolicy()
    obs = {
        "d_f": np.full(2, 150.0),
        "d_l": np.full(2, 150.0),
        "d_r": np.full(2, 150.0),
        "goal_bearing_rad": np.array([0.5, -0.5]),  # left, right
        "goal_distance_cm": np.full(2, 200.0),
        "x_cm": np.zeros(2),
        "y_cm": np.zeros(2),
        "heading_rad": np.zeros(2),
        "ranges": np.full((2, 14), 100.0),
    }
    v_r, v_l, _ = policy(obs)
    assert v_r[0] > v_l[0] > 0 and v_l[1] > v_r[1] > 0
    theta = mlp_start()[0].copy()
    layout = mlp_layout()
    theta[layout.names.index("v_r.bias")] = -4.0  # the right wheel backwards: it turns right
    v_r, v_l, _ = MLPPolicy(theta)(obs)
    assert (v_r < 0).all() and (v_l > 0).all()


def test_the_compiled_rollout_drives_as_the_numpy_episode_and_each_robot_its_own_weights():
    arenas = benchmark_arenas("sparse", 3)
    rng = np.random.default_rng(1)
    start, lower, upper = mlp_start()
    thetas = np.clip(start + rng.normal(0.0, 0.5, (3, start.size)), lower, upper)
    table = rollout(MLPPolicy(thetas), arenas, [0, 1, 2])
    for b in range(3):
        episode = run_episode(MLPPolicy(thetas[b]), arenas[b])
        for key in ("reached", "collided", "path_length_cm", "time_s"):
            assert table[key][b] == pytest.approx(episode.metrics[key], rel=1e-9, abs=1e-9), (b, key)
    swapped = rollout(MLPPolicy(thetas[::-1]), arenas, [0, 1, 2])
    assert swapped["path_length_cm"][2] == pytest.approx(
        run_episode(MLPPolicy(thetas[0]), arenas[2]).metrics["path_length_cm"]
    )


def test_its_parameters_round_trip_through_yaml(tmp_path):
    theta = np.random.default_rng(0).normal(size=len(mlp_layout().names))
    path = tmp_path / "theta.yaml"
    path.write_text(theta_to_yaml(theta))
    assert np.array_equal(theta_from_yaml(path), theta)
    path.write_text(theta_to_yaml(theta[:-1]))
    with pytest.raises(ValueError, match="not the parameters of an MLP of 8 hidden units"):
        theta_from_yaml(path)
    with pytest.raises(ValueError, match="178 finite parameters"):
        MLPPolicy(np.full(178, np.nan))


def test_the_start_reaches_an_open_goal():
    episode = run_episode(MLPPolicy(), load_env(CONF / "env" / "walls.yaml"))
    assert episode.metrics["reached"] == 1
