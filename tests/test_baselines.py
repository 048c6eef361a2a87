"""The baselines in sim/policies: each one's own behaviour, compiled and stepped from Python alike."""

from __future__ import annotations

import numpy as np
import pytest

from sim import ExpertPolicy, generate_suite, parse_arena, rollout, run_episode
from sim.policies import StraightPolicy


class Stepped:
    """The same policy without its compiled form (its wheel range kept): rollout steps it from Python."""

    def __init__(self, policy):
        self.policy, self.wheel_limits_cm_s = policy, policy.wheel_limits_cm_s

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


@pytest.mark.parametrize("level", ["sparse", "dense"])
def test_straight_compiled_drives_as_stepped_from_python(level):
    arenas = generate_suite(level, 8, seed=4)
    fast = rollout(StraightPolicy(), arenas, np.arange(8))
    slow = rollout(Stepped(StraightPolicy()), arenas, np.arange(8))
    assert list(fast["outcome"]) == list(slow["outcome"])
    # scalar and NumPy trigonometry differ in the last bit, and a path amplifies it: within 0.01 mm
    np.testing.assert_allclose(fast["path_length_cm"], slow["path_length_cm"], rtol=0, atol=1e-3)


@pytest.mark.slow
def test_straight_under_physics_turns_in_place_and_reaches_the_goal():
    ep = run_episode(StraightPolicy(), open_arena(heading_deg=180.0), backend="pybullet")
    assert ep.metrics["reached"] == 1 and ep.metrics["path_length_cm"] < 1.05 * 175
