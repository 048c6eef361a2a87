"""Robot profiles: ideal changes nothing; khepera_real's imperfections are seeded and each matters."""

import numpy as np
import pytest

from sim import parse_arena, run_episode
from sim.profiles import RobotProfile, robot_profile
from sim.rollout import rollout

ARENA = parse_arena(
    {
        "name": "open",
        "arena": {"width": 600, "height": 600},
        "start": {"x": 50, "y": 300},
        "goal": {"x": 590, "y": 590},
        "max_time_s": 20,
    }
)


def schedule():
    """A 20 s open-loop wheel-speed sequence with abrupt changes every 5 s."""
    state = {"k": 0}

    def policy(obs):
        k = state["k"]
        state["k"] += 1
        v = [(12.0, 12.0), (14.0, 9.0), (8.0, 15.0), (16.7, 16.7)][(k // 50) % 4]
        return np.array([v[0]]), np.array([v[1]])

    return policy


def final_pose(profile, **kwargs):
    ep = run_episode(schedule(), ARENA, profile=profile, sensors="narrow", **kwargs)
    row = ep.trajectory.iloc[-1]
    return np.array([row.x, row.y, row.heading]), ep.metrics["path_length_cm"]


def test_ideal_changes_nothing():
    assert robot_profile("ideal").is_ideal and RobotProfile().is_ideal
    a = run_episode(schedule(), ARENA, sensors="narrow").trajectory
    b = run_episode(schedule(), ARENA, sensors="narrow", profile=robot_profile("ideal")).trajectory
    assert a.equals(b)


def test_khepera_real_is_seeded_and_documented():
    one, two, other = (robot_profile("khepera_real", seed=s) for s in (1, 1, 2))
    assert one == two and one != other and not one.is_ideal
    assert abs(one.wheel_scale_right - 1) <= 0.005 and abs(one.wheel_scale_left - 1) <= 0.005
    assert one.axle_scale == 1.05 and one.motor_tau_s == 0.05 and one.us_dropout == 0.02


@pytest.mark.parametrize("field, value", [("wheel_scale_right", 1.005), ("axle_scale", 1.1), ("motor_tau_s", 0.2)])
def test_each_imperfection_alone_moves_the_robot(field, value):
    ideal, _ = final_pose("ideal")
    alone, _ = final_pose(robot_profile("ideal", **{field: value}))
    assert np.hypot(*(alone[:2] - ideal[:2])) > 1.0  # cm, after 20 s


def test_the_gap_to_the_ideal_robot_is_of_the_papers_size():
    ideal, _ = final_pose("ideal")
    gaps = []
    for seed in range(5):
        real, _ = final_pose("khepera_real", seed=seed)
        gaps.append(np.hypot(*(real[:2] - ideal[:2])))
    travelled = 20 * 12.9  # cm, roughly
    assert 0.01 < np.median(gaps) / travelled < 0.25


def test_motor_lag_starts_from_standstill():
    lagged = run_episode(schedule(), ARENA, sensors="narrow", profile=robot_profile("ideal", motor_tau_s=0.3))
    ideal = run_episode(schedule(), ARENA, sensors="narrow")
    first = lambda ep: np.hypot(*(ep.trajectory[["x", "y"]].iloc[1] - ep.trajectory[["x", "y"]].iloc[0]))  # noqa: E731
    assert first(lagged) < 0.5 * first(ideal)


def test_rollout_takes_the_profile_too():
    table = rollout(schedule(), [ARENA], [0], sensors="narrow", profile=robot_profile("ideal", axle_scale=1.1))
    single = run_episode(schedule(), ARENA, sensors="narrow", profile=robot_profile("ideal", axle_scale=1.1))
    assert table["path_length_cm"][0] == pytest.approx(single.metrics["path_length_cm"], rel=1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [({"axle_scale": 0}, "axle_scale"), ({"motor_tau_s": -1}, "motor_tau_s"), ({"us_dropout": 1.0}, "us_dropout")],
)
def test_bad_profiles(kwargs, match):
    with pytest.raises(ValueError, match=match):
        RobotProfile(**kwargs)
    with pytest.raises(ValueError, match="robot profile"):
        robot_profile("perfect")
