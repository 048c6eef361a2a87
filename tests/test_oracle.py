"""The oracle: narrow corridors, a head-on mover, an arena no plan solves, and the plan driven as planned."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim import KHEPERA3, Arena, Box, MovingCircle, run_episode
from sim.oracle import OraclePolicy, Unsolvable, plan_route
from sim.policies import StraightPolicy


def corridor(width_cm: float, angle_deg: float = 30.0) -> Arena:
    """A 2.5 m arena whose only way is a straight corridor ``width_cm`` wide at ``angle_deg``, start and goal
    at its ends."""
    a = math.radians(angle_deg)
    u, n = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
    centre = np.array([125.0, 125.0])
    sides = [centre + side * n * (width_cm / 2 + 100.0) for side in (-1, 1)]
    boxes = tuple(Box(float(x), float(y), 400.0, 200.0, a) for x, y in sides)
    (sx, sy), (gx, gy) = centre - 100 * u, centre + 100 * u
    return Arena("corridor", 250.0, 250.0, (sx, sy, 2.0), (gx, gy, 5.0), boxes=boxes, source="corridor")


def test_the_oracle_passes_a_corridor_of_1_15_robot_diameters():
    arena = corridor(1.15 * KHEPERA3.diameter_cm)
    episode = run_episode(OraclePolicy(arena), arena)
    assert episode.metrics["reached"] == 1 and episode.metrics["collided"] == 0
    assert 0.0 <= episode.metrics["min_clearance_cm"] < 1.0  # it did squeeze through


def test_a_corridor_narrower_than_the_robot_is_unsolvable_in_one_line():
    arena = corridor(0.95 * KHEPERA3.diameter_cm)
    with pytest.raises(Unsolvable) as error:
        plan_route(arena)
    assert "corridor: unsolvable" in str(error.value) and "\n" not in str(error.value)


def head_on() -> Arena:
    """An open strip: the goal straight ahead, a mover driving from near the goal down the same line."""
    mover = MovingCircle(8.0, ((200.0, 50.0), (40.0, 50.0)), 12.0, "pingpong")
    return Arena("head_on", 250.0, 100.0, (20.0, 50.0, 0.0), (230.0, 50.0, 5.0), moving=(mover,), source="head_on")


def test_the_oracle_waits_for_or_dodges_a_head_on_mover_where_driving_straight_collides():
    arena = head_on()
    straight = run_episode(StraightPolicy(), arena)
    assert straight.metrics["collided"] == 1
    episode = run_episode(OraclePolicy(arena), arena)
    assert episode.metrics["reached"] == 1 and episode.metrics["collided"] == 0
    traj = episode.trajectory
    mover = arena.moving[0].position(traj["t"].to_numpy())
    gap = np.hypot(traj["x"] - mover[:, 0], traj["y"] - mover[:, 1])
    assert gap.min() >= KHEPERA3.radius_cm + arena.moving[0].r  # it met the mover and kept clear of it
    assert gap.min() < KHEPERA3.radius_cm + arena.moving[0].r + 10.0


def sealed() -> Arena:
    """A wall across the arena whose only gap holds a mover that never leaves it."""
    walls = (Box(60.0, 14.0, 3.0, 28.0), Box(60.0, 66.0, 3.0, 28.0))  # the gap: y 28..52
    mover = MovingCircle(12.0, ((60.0, 40.0), (60.0, 41.0)), 0.0, "pingpong")
    ends = (20.0, 40.0, 0.0), (100.0, 40.0, 5.0)
    return Arena("sealed", 120.0, 80.0, *ends, boxes=walls, moving=(mover,), source="sealed")


def test_an_arena_a_mover_seals_for_ever_is_reported_unsolvable_in_one_line():
    arena = sealed()
    with pytest.raises(Unsolvable) as error:
        plan_route(arena)
    message = str(error.value)
    assert message.startswith("sealed: unsolvable: no plan reaches the goal by 60 s") and "\n" not in message
    assert "no plan in time" in message and "gave up" not in message  # the search proved it: no budget ran out
    policy = OraclePolicy(arena)
    episode = run_episode(policy, arena)
    assert episode.metrics["gave_up"] == 1 and policy.reason == message
    open_gap = Arena(**{**arena.__dict__, "moving": ()})
    assert run_episode(OraclePolicy(open_gap), open_gap).metrics["reached"] == 1  # the gap alone is passable


def test_the_kinematic_drive_is_the_plan():
    arena = head_on()
    plan = plan_route(arena)
    episode = run_episode(OraclePolicy(arena), arena)
    driven = episode.trajectory[["x", "y", "heading"]].to_numpy()
    assert len(driven) <= len(plan.poses) and np.abs(driven - plan.poses[: len(driven)]).max() < 1e-9
    assert (np.abs(plan.wheels) <= KHEPERA3.v_max_cm_s).all()
    assert ((plan.wheels == 0).all(axis=1) | (np.abs(plan.wheels).min(axis=1) > 0)).all()  # waits or drives


def test_the_oracle_replans_from_the_measured_pose_when_pushed_off_its_plan():
    arena = head_on()
    policy = OraclePolicy(arena)
    obs = {"x_cm": np.array([20.0]), "y_cm": np.array([50.0]), "heading_rad": np.array([0.0])}
    policy(obs)
    assert policy.plans == 1
    policy({"x_cm": np.array([20.0]), "y_cm": np.array([53.0]), "heading_rad": np.array([0.3])})
    assert policy.plans == 2 and tuple(policy.plan.poses[0]) == (20.0, 53.0, 0.3)


@pytest.mark.parametrize("bad", [dict(dt_s=0.0), dict(replan_cm=-1.0), dict(dt_s=float("nan"))])
def test_bad_settings_fail_at_once(bad):
    with pytest.raises(ValueError):
        OraclePolicy(head_on(), **bad)
