"""The baselines in sim/policies: each one's own behaviour, compiled and stepped from Python alike."""

from __future__ import annotations

import numpy as np
import pytest

from sim import ExpertPolicy, generate_suite, parse_arena, rollout, run_episode
from sim.policies import ApfPolicy, StraightPolicy


class Stepped:
    """The same policy without its compiled form (its wheel range and reset kept): rollout steps it from Python."""

    def __init__(self, policy):
        self.policy, self.wheel_limits_cm_s = policy, policy.wheel_limits_cm_s

    def reset(self, n_robots):
        if hasattr(self.policy, "reset"):
            self.policy.reset(n_robots)

    def __call__(self, obs):
        return self.policy(obs)


def open_arena(heading_deg=180.0, obstacles=()):
    return parse_arena(
        {
            "name": "open",
            "arena": {"width": 300, "height": 200},
            "start": {"x": 60, "y": 100, "heading_deg": heading_deg},
            "goal": {"x": 240, "y": 100, "radius": 5},
            "obstacles": list(obstacles),
        }
    )


def test_straight_turns_in_place_toward_a_goal_behind_it_and_drives_the_straight_line():
    ep = run_episode(StraightPolicy(), open_arena(heading_deg=180.0))
    assert ep.metrics["reached"] == 1
    assert (ep.trajectory[["v_r", "v_l"]].min() < 0).any()  # a wheel ran backwards: it turned on the spot
    assert ep.metrics["path_length_cm"] < 1.02 * 175  # 180 cm less the goal's radius, as the crow flies


def test_straight_sees_nothing_and_collides_with_what_stands_in_the_way():
    ep = run_episode(StraightPolicy(), open_arena(obstacles=[{"type": "circle", "x": 150, "y": 100, "r": 15}]))
    assert ep.metrics["collided"] == 1


def test_straight_fails_the_traps_the_expert_solves():
    traps = generate_suite("trap", 6, seed=2)
    floor = rollout(StraightPolicy(), traps, np.arange(6))
    assert floor["reached"].sum() == 0
    assert all(run_episode(ExpertPolicy(a), a).metrics["reached"] == 1 for a in traps[:3])


@pytest.mark.slow
def test_straight_under_physics_turns_in_place_and_reaches_the_goal():
    ep = run_episode(StraightPolicy(), open_arena(heading_deg=180.0), backend="pybullet")
    assert ep.metrics["reached"] == 1 and ep.metrics["path_length_cm"] < 1.05 * 175


DISC = [{"type": "circle", "x": 150, "y": 100, "r": 15}]


def test_apf_passes_the_disc_that_straight_runs_into():
    ep = run_episode(ApfPolicy(), open_arena(obstacles=DISC))
    assert ep.metrics["reached"] == 1 and ep.metrics["min_clearance_cm"] > 2.0
    assert run_episode(StraightPolicy(), open_arena(obstacles=DISC)).metrics["collided"] == 1


def test_apf_detects_a_stall_and_escapes_on_alternate_sides():
    policy = ApfPolicy(window_s=1.0, escape_s=0.5)  # a window of 10 steps, an escape of 5
    policy.reset(1)
    wall_ahead = np.full((1, 14), 400.0)
    wall_ahead[0, 2] = 25.0  # us_front sees a wall straight ahead; the goal lies beyond it
    obs = {"goal_bearing_rad": np.zeros(1), "ranges": wall_ahead, "x_cm": np.array([50.0]), "y_cm": np.array([50.0])}
    sides, left = [], 0.0
    for _ in range(40):  # standing still: every window is a stall
        policy(obs)
        if policy.memory[0, 3] > left:  # an escape started (its steps left went up)
            sides.append(policy.memory[0, 4])
        left = policy.memory[0, 3]
    assert len(sides) >= 2 and sides[0] == -sides[1]  # it tries one side, then the other
    moving = dict(obs)
    policy.reset(1)
    for k in range(40):  # driving on: no stall
        moving["x_cm"] = np.array([50.0 + 1.5 * k])
        policy(moving)
        assert policy.memory[0, 3] <= 0


@pytest.mark.parametrize("make", [StraightPolicy, ApfPolicy])
@pytest.mark.parametrize("level", ["sparse", "cluttered"])
def test_the_compiled_form_drives_as_the_numpy_one(make, level):
    arenas = generate_suite(level, 8, seed=4)
    fast = rollout(make(), arenas, np.arange(8))
    slow = rollout(Stepped(make()), arenas, np.arange(8))
    assert list(fast["outcome"]) == list(slow["outcome"])
    # scalar and NumPy trigonometry differ in the last bit, and a path amplifies it: within 0.01 mm
    np.testing.assert_allclose(fast["path_length_cm"], slow["path_length_cm"], rtol=0, atol=1e-3)


@pytest.mark.slow
def test_apf_under_physics_passes_the_disc():
    ep = run_episode(ApfPolicy(), open_arena(obstacles=DISC), backend="pybullet")
    assert ep.metrics["reached"] == 1 and ep.metrics["collided"] == 0
