"""Every episode gets one outcome class (sim.outcomes), the same in run_episode and in both rollout loops."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from sim import parse_arena, rollout, run_episode
from sim.observation import GOAL_DISTANCE
from sim.outcomes import PROGRESS_WINDOW_S, outcome, progress_step


def arena(max_time_s=40.0, heading_deg=0.0):
    return parse_arena(
        {
            "name": "open",
            "arena": {"width": 300, "height": 200},
            "start": {"x": 40, "y": 100, "heading_deg": heading_deg},
            "goal": {"x": 260, "y": 100, "radius": 5},
            "max_time_s": max_time_s,
        }
    )


def ahead(obs):
    """Toward the goal at full speed, steering by its bearing."""
    turn = np.clip(2.0 * obs["goal_bearing_rad"], -1, 1)
    return 16.7 - 10 * np.maximum(-turn, 0), 16.7 - 10 * np.maximum(turn, 0)


def crawl(obs):
    return np.full_like(obs["d_f"], 6.7), np.full_like(obs["d_f"], 6.7)


def circle(obs):
    return np.full_like(obs["d_f"], 16.7), np.full_like(obs["d_f"], 6.7)


class QuitsAfterOneSecond:
    def __init__(self):
        self.steps = 0

    def __call__(self, obs):
        self.steps += 1
        v = np.full_like(obs["d_f"], 10.0)
        return v, v, np.full(v.shape, self.steps > 10)


CASES = [
    ("reached", ahead, arena()),
    ("collided", crawl, arena(heading_deg=180.0)),  # straight into the wall behind it
    ("trapped", circle, arena()),  # circles on the spot, no closer
    ("too_slow", crawl, arena(max_time_s=20.0)),  # 134 cm in 20 s of the 215 to go, closer all the time
]


@pytest.mark.parametrize("expected, policy, env", CASES)
def test_hand_made_episodes_get_their_class_in_every_loop(expected, policy, env):
    ep = run_episode(policy, env)
    batched = rollout(policy, [env], np.zeros(1, np.int64))
    assert batched["outcome"][0] == expected
    assert ep.metrics[expected] == 1 and sum(ep.metrics[k] for k in ("reached", "collided", "trapped", "too_slow")) == 1
    assert ep.metrics["timeout"] == int(expected in ("trapped", "too_slow"))
    assert batched["time_s"][0] == pytest.approx(ep.metrics["time_s"])


def test_a_policy_that_gives_up_ends_its_episode_so():
    ep = run_episode(QuitsAfterOneSecond(), arena())
    assert ep.metrics["gave_up"] == 1 and ep.metrics["timeout"] == 0 and ep.metrics["time_s"] == pytest.approx(1.0)
    table = rollout(QuitsAfterOneSecond(), [arena()], np.zeros(1, np.int64))
    assert table["outcome"][0] == "gave_up" and table["time_s"][0] == pytest.approx(1.0)


@njit(cache=True)
def _quit_at_once(params, b, obs, memory, out):
    out[0] = out[1] = 10.0
    out[2] = 1.0 if obs[GOAL_DISTANCE] < params[b] else 0.0  # give up once nearer the goal than this robot's distance


class CompiledQuitter:
    """A compiled policy that gives up once within ``near`` cm of the goal."""

    def __init__(self, near):
        self.near = np.asarray(near, dtype=np.float64)

    def compiled(self):
        return _quit_at_once, self.near, 1

    def __call__(self, obs):
        v = np.full_like(obs["d_f"], 10.0)
        return v, v, obs["goal_distance_cm"] < self.near


def test_the_compiled_loop_lets_its_policy_give_up_as_the_python_loop_does():
    near = np.array([200.0, 150.0, 0.0])  # the last never gives up: it reaches the goal
    fast = rollout(CompiledQuitter(near), [arena()] * 3, np.arange(3))
    slow = rollout(lambda obs: CompiledQuitter(near)(obs), [arena()] * 3, np.arange(3))
    assert list(fast["outcome"]) == ["gave_up", "gave_up", "reached"]
    assert fast[["outcome", "time_s"]].equals(slow[["outcome", "time_s"]])


def test_progress_and_the_class_of_a_timeout():
    distances = np.array([100.0, 98.0, 94.0, 94.5, 88.9, 90.0, 89.5])
    assert progress_step(distances) == 4  # 100 -> 94 and 94 -> 88.9: each more than 5 cm closer
    steps = int(PROGRESS_WINDOW_S / 0.1)
    assert outcome(reached=False, collided=False, gave_up=False, end_step=steps, progress=0, dt_s=0.1) == "trapped"
    assert outcome(reached=False, collided=False, gave_up=False, end_step=steps, progress=1, dt_s=0.1) == "too_slow"
    with pytest.raises(ValueError, match="contradicts"):
        from sim.episode import summary_metrics

        summary_metrics(
            arena(),
            reached=True,
            collided=False,
            path_length_cm=1,
            time_s=1,
            turn_rad=0,
            min_clearance=1,
            how="trapped",
        )


def test_a_suites_statistics_count_each_outcome_and_take_medians_over_the_successes():
    import pandas as pd

    from sim import suite_outcomes, wilson

    table = pd.DataFrame(
        {
            "reached": [1, 1, 1, 0, 0],
            "collided": [0, 0, 0, 1, 0],
            "timeout": [0, 0, 0, 0, 1],
            "trapped": [0, 0, 0, 0, 1],
            "too_slow": [0, 0, 0, 0, 0],
            "gave_up": [0, 0, 0, 0, 0],
            "path_ratio": [1.1, 1.3, 1.2, np.nan, np.nan],
            "time_s": [10.0, 30.0, 20.0, 5.0, 60.0],
            "smoothness": [1.0, 3.0, 2.0, 9.0, 9.0],
            "spl": [0.9, 0.7, 0.8, 0.0, 0.0],
        }
    )
    o = suite_outcomes(table)
    assert o["arenas"] == 5 and o["reached_rate"] == 0.6 and o["collided_rate"] == 0.2 and o["too_slow_rate"] == 0
    assert (o["reached_rate_lo"], o["reached_rate_hi"]) == wilson(3, 5)
    assert o["median_path_ratio"] == pytest.approx(1.2) and o["median_time_s"] == 20.0  # the failures left out
    assert o["median_smoothness_rad"] == 2.0 and o["spl"] == pytest.approx(0.48)


def test_the_physics_check_drives_each_arena_under_pybullet_with_its_own_noise_seed():
    from scenes import DISC, open_arena

    from sim.benchmark import physics_check
    from sim.policies import ApfPolicy
    from sim.sensors import sensor_model

    arenas = [open_arena(DISC, max_time_s=8.0)] * 2
    sensors = sensor_model("groups")
    table, summary = physics_check(lambda a: ApfPolicy(), arenas, dt_s=0.1, sensors=sensors, seed=7)
    on = dict(backend="pybullet", profile="khepera_real", sensors=sensors)
    alone = [run_episode(ApfPolicy(), a, seed=7 + i, **on).metrics["path_length_cm"] for i, a in enumerate(arenas)]
    assert table["path_length_cm"].tolist() == alone and alone[0] != alone[1]  # the same arena, other noise
    assert summary["physics_arenas"] == 2 and summary["physics_timeout_rate"] == 1.0  # 8 s is too short for 1.8 m
