"""How an episode ended: every episode gets exactly one outcome class.

``reached``   the robot entered the goal disc;
``collided``  it touched an obstacle, a wall or a moving obstacle first;
``gave_up``   its policy declared the goal unreachable (a Bug-style planner back at its hit point);
``trapped``   it ran out of time without progress: its distance to the goal improved by less than
              ``PROGRESS_CM`` over the last ``PROGRESS_WINDOW_S`` (circling, oscillating, stuck in a pocket,
              revisiting the same places);
``too_slow``  it ran out of time while still making progress.

Progress is a ratchet: the step at which the distance to the goal last fell more than ``PROGRESS_CM`` below the
best distance at the previous such step (the first step counts).  Every loop (``run_episode``, the
Python-stepped and the compiled rollout) keeps it the same way.
"""

from __future__ import annotations

import math

import numpy as np

OUTCOMES = ("reached", "collided", "trapped", "too_slow", "gave_up")
PROGRESS_CM = 5.0
PROGRESS_WINDOW_S = 20.0


def progress_step(goal_distance_cm: np.ndarray) -> int:
    """The last step of progress (the module docstring) along a trajectory's goal distances (T,) cm."""
    best, last = math.inf, 0
    for t, distance in enumerate(np.asarray(goal_distance_cm, dtype=np.float64)):
        if distance < best - PROGRESS_CM:
            best, last = distance, t
    return last


def outcome(*, reached: bool, collided: bool, gave_up: bool, end_step: int, progress: int, dt_s: float) -> str:
    """The outcome class of an episode that ended at ``end_step`` with its last progress at step ``progress``."""
    if reached:
        return "reached"
    if collided:
        return "collided"
    if gave_up:
        return "gave_up"
    return "trapped" if (end_step - progress) * dt_s >= PROGRESS_WINDOW_S - 1e-9 else "too_slow"
