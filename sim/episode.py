"""Episodes: a policy drives the robot from the start until it reaches the goal,
collides or runs out of time; the trajectory and the metrics of docs/simulation.md."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from .arena import Arena, ArenaError
from .backends import make_robot
from .outcomes import OUTCOMES, outcome, progress_step
from .planner import optimal_path
from .profiles import RobotProfile, robot_profile
from .robot import KHEPERA3, Robot
from .sensors import SensorModel, sensor_model

METRICS = (
    "reached",
    "collided",
    "timeout",
    "trapped",
    "too_slow",
    "gave_up",
    "path_length_cm",
    "time_s",
    "optimal_length_cm",
    "path_ratio",
    "spl",
    "min_clearance_cm",
    "mean_speed_cm_s",
    "smoothness",
)


@dataclass
class Episode:
    """``trajectory``: DataFrame with t, x, y, heading, v_r, v_l, d_f, d_l, d_r, goal_distance
    (cm, s, rad); ``metrics``: dict of the metrics in docs/simulation.md, by those names."""

    trajectory: pd.DataFrame
    metrics: dict


def sensing_and_profile(sensors, profile, robot: Robot, seed: int) -> tuple[SensorModel, RobotProfile]:
    """The sensor model with the profile's ultrasonic noise and dropouts added, and the profile."""
    model = sensor_model(sensors, robot) if isinstance(sensors, str) else sensors
    prof = robot_profile(profile, seed=seed) if isinstance(profile, str) else profile
    if prof.us_noise_sd_cm or prof.us_dropout:
        model = replace(
            model,
            noise_sd_cm=math.hypot(model.noise_sd_cm, prof.us_noise_sd_cm),
            dropout=1.0 - (1.0 - model.dropout) * (1.0 - prof.us_dropout),
        )
    return model, prof


def wheel_limits(policy, robot: Robot = KHEPERA3) -> tuple[float, float]:
    """The range (cm/s) a policy's commands are clipped to: its own ``wheel_limits_cm_s``, else the robot's."""
    low, high = getattr(policy, "wheel_limits_cm_s", (robot.v_min_cm_s, robot.v_max_cm_s))
    if not (math.isfinite(low) and math.isfinite(high) and low < high and max(abs(low), abs(high)) <= 100.0):
        raise ValueError(f"wheel_limits_cm_s must be finite, low < high, within 100 cm/s, got {(low, high)!r}")
    return float(low), float(high)


def summary_metrics(
    arena: Arena,
    *,
    reached: bool,
    collided: bool,
    path_length_cm: float,
    time_s: float,
    turn_rad: float,
    min_clearance: float,
    robot: Robot = KHEPERA3,
    how: str | None = None,
) -> dict:
    """The metrics of docs/simulation.md from an episode's totals.

    ``optimal_length_cm`` is the planner's shortest path less the goal's
    radius (an episode ends on entering the goal disc).  ``how``: the outcome
    class (``sim.outcomes``), one-hot in ``reached`` ... ``gave_up``; ``timeout``
    is ``trapped`` or ``too_slow``.  Without it, a timeout counts as too slow.
    """
    how = how or ("reached" if reached else "collided" if collided else "too_slow")
    if how not in OUTCOMES or (how == "reached") != bool(reached) or (how == "collided") != bool(collided):
        raise ValueError(f"outcome {how!r} contradicts reached={reached}, collided={collided}")
    try:
        optimal = max(optimal_path(arena, robot_radius_cm=robot.radius_cm).length_cm - arena.goal[2], 0.0)
    except ArenaError:  # e.g. a start in collision: no optimum to compare with
        optimal = float("nan")
    return {
        "reached": int(reached),
        "collided": int(collided),
        "timeout": int(how in ("trapped", "too_slow")),
        "trapped": int(how == "trapped"),
        "too_slow": int(how == "too_slow"),
        "gave_up": int(how == "gave_up"),
        "path_length_cm": float(path_length_cm),
        "time_s": float(time_s),
        "optimal_length_cm": optimal,
        "path_ratio": path_length_cm / optimal if reached and optimal > 0 else float("nan"),  # of successes only
        "spl": float(reached) * optimal / max(path_length_cm, optimal)
        if optimal > 0
        else float(reached and optimal == 0),
        "min_clearance_cm": float(min_clearance),
        "mean_speed_cm_s": path_length_cm / time_s if time_s > 0 else 0.0,
        "smoothness": float(turn_rad),
    }


def episode_metrics(
    traj: pd.DataFrame,
    arena: Arena,
    *,
    reached: bool,
    collided: bool,
    min_clearance: float,
    robot: Robot = KHEPERA3,
    gave_up: bool = False,
    dt_s: float = 0.1,
) -> dict:
    """The metrics of one trajectory (smoothness: total absolute heading change, rad)."""
    length = float(np.hypot(np.diff(traj["x"]), np.diff(traj["y"])).sum())
    turn = float(np.abs(np.diff(np.unwrap(traj["heading"].to_numpy()))).sum())
    how = outcome(
        reached=reached,
        collided=collided,
        gave_up=gave_up,
        end_step=len(traj) - 1,
        progress=progress_step(traj["goal_distance"].to_numpy()),
        dt_s=dt_s,
    )
    return summary_metrics(
        arena,
        reached=reached,
        collided=collided,
        path_length_cm=length,
        time_s=float(traj["t"].iloc[-1]),
        turn_rad=turn,
        min_clearance=min_clearance,
        robot=robot,
        how=how,
    )


def run_episode(
    policy,
    env: Arena,
    *,
    backend: str = "kinematic",
    seed: int = 0,
    dt_s: float = 0.1,
    sensors: str | SensorModel = "groups",
    profile: str | RobotProfile = "ideal",
    robot: Robot = KHEPERA3,
    start=None,
    physics=None,
) -> Episode:
    """Drive ``policy`` in ``env`` until the goal, a collision or ``env.max_time_s``.

    Parameters
    ----------
    policy : callable
        Maps an observation dict of (1,) arrays (``d_f``, ``d_l``, ``d_r``,
        ``goal_bearing_rad``, ``goal_distance_cm``, the pose, ``ranges``
        (1, 14)) to ``(v_r, v_l)`` in cm/s; commands are clipped to the wheel limits.
        A policy may return ``(v_r, v_l, gave_up)``: a true ``gave_up`` declares the
        goal unreachable and ends the episode (outcome ``gave_up``).  A policy that
        keeps state between steps has ``reset(n_robots)``, called before the first.
    backend : 'kinematic' or 'pybullet'
        Exact arcs with geometric contact, or PyBullet physics with contact
        points (collision = the chassis touching anything).
    seed : int
        Seeds the sensor noise, if the model has any, and the profile's draw.
    dt_s : float
        Control step (for PyBullet a whole number of physics steps).
    sensors : 'groups', 'narrow', 'paper_literal' or a SensorModel
    profile : 'ideal', 'khepera_real' or a RobotProfile
        The robot's imperfections (``khepera_real`` drawn from ``seed``); its
        ultrasonic noise and dropouts add to the sensor model's.
    start : (x, y, heading_rad), optional
        Instead of the arena's start.
    physics : sim.physics.PhysicsSettings, optional (PyBullet only)
    """
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f"dt_s must be > 0, got {dt_s!r}")
    model, prof = sensing_and_profile(sensors, profile, robot, seed)
    if hasattr(policy, "for_arenas"):  # a policy that lays something over the arena (a map)
        policy = policy.for_arenas([env], [0])
    low, high = wheel_limits(policy, robot)
    if hasattr(policy, "reset"):
        policy.reset(1)  # a policy that keeps state starts clean
    rng = np.random.default_rng(seed)
    body = make_robot(backend, env, start=start, robot=robot, profile=prof, physics=physics)
    motor = np.zeros(2)  # lagged motor speeds (nominal cm/s), from standstill
    gr = env.goal[2]
    rows = []
    t = 0.0
    reached = collided = touched = gave_up = False
    min_clear = np.inf
    n_steps = int(round(env.max_time_s / dt_s))
    try:
        for step in range(n_steps + 1):
            obs, clear = body.observe(model, rng)
            min_clear = min(min_clear, clear)
            dist = float(obs["goal_distance_cm"][0])
            reached = dist <= gr
            collided = not reached and (touched or clear < 0.0)
            command = None if reached or collided or step == n_steps else policy(obs)
            v_r, v_l, gave_up, done = _wheel_command(command, low, high)
            x, y, heading = obs["x_cm"][0], obs["y_cm"][0], obs["heading_rad"][0]
            rows.append((t, x, y, heading, v_r, v_l, obs["d_f"][0], obs["d_l"][0], obs["d_r"][0], dist))
            if done:
                break
            motor[0], motor[1], _, _ = prof.wheel_speeds(v_r, v_l, motor[0], motor[1], dt_s)
            touched = body.drive(motor[0], motor[1], dt_s)
            t = (step + 1) * dt_s
    finally:
        body.close()
    traj = pd.DataFrame(rows, columns=["t", "x", "y", "heading", "v_r", "v_l", "d_f", "d_l", "d_r", "goal_distance"])
    metrics = episode_metrics(
        traj, env, reached=reached, collided=collided, min_clearance=min_clear, robot=robot, gave_up=gave_up, dt_s=dt_s
    )
    return Episode(traj, metrics)


def _wheel_command(command, low: float, high: float):
    """``(v_r, v_l, gave_up, done)`` from a policy's answer (None: the episode ends here), clipped to the
    wheel limits (cm/s); NaN speeds once done."""
    gave_up = command is not None and len(command) > 2 and bool(np.asarray(command[2]).reshape(-1)[0])
    done = command is None or gave_up
    v_r, v_l = (np.array([np.nan]), np.array([np.nan])) if done else command[:2]
    v_r = float(np.clip(np.asarray(v_r, dtype=np.float64).reshape(1)[0], low, high))
    v_l = float(np.clip(np.asarray(v_l, dtype=np.float64).reshape(1)[0], low, high))
    return v_r, v_l, gave_up, done


def open_loop(
    env: Arena,
    wheel_speeds,
    *,
    backend: str = "kinematic",
    dt_s: float = 0.1,
    profile: str | RobotProfile = "ideal",
    seed: int = 0,
    robot: Robot = KHEPERA3,
    start=None,
    physics=None,
) -> pd.DataFrame:
    """Poses under a fixed wheel-speed sequence (T, 2) of (v_r, v_l) cm/s, one row per control step.

    No sensing and no stopping: the robot drives through whatever it meets.
    Returns a DataFrame with t, x, y, heading and ``touched`` (a contact during the step).
    """
    speeds = np.asarray(wheel_speeds, dtype=np.float64).reshape(-1, 2)
    if not np.isfinite(speeds).all():
        raise ValueError("wheel_speeds must be finite")
    prof = robot_profile(profile, seed=seed) if isinstance(profile, str) else profile
    body = make_robot(backend, env, start=start, robot=robot, profile=prof, physics=physics)
    motor = np.zeros(2)
    rows = [(0.0, *body.pose(), False)]
    try:
        for k, (v_r, v_l) in enumerate(speeds):
            motor[0], motor[1], _, _ = prof.wheel_speeds(v_r, v_l, motor[0], motor[1], dt_s)
            touched = body.drive(motor[0], motor[1], dt_s)
            rows.append(((k + 1) * dt_s, *body.pose(), touched))
    finally:
        body.close()
    return pd.DataFrame(rows, columns=["t", "x", "y", "heading", "touched"])
