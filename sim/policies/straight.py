"""The goal tracker alone: turn toward the goal, in place when it lies behind, and drive at it.

The floor of every comparison: it sees no obstacle.  Its wheels run over the robot's
full range, backwards too (``WHEEL_LIMITS_CM_S``), so it can turn in place; the
paper's controllers keep their own 6.7-16.7 cm/s.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..observation import GOAL_BEARING
from ..robot import KHEPERA3
from .ranging import require


@njit(cache=True, error_model="numpy")
def straight_step(params, b, obs, memory, out):
    """Compiled form (``sim.closed_loop``): ``params`` = (gain 1/s per rad, top speed cm/s, half the axle cm)."""
    gain, v_max, half_axle = params
    bearing = obs[GOAL_BEARING]
    forward = v_max * max(math.cos(bearing), 0.0)  # no headway while the goal is abeam or behind
    spin = gain * bearing * half_axle  # cm/s of each wheel for the turn
    scale = max(1.0, (forward + abs(spin)) / v_max)  # the turn keeps priority within the wheels' range
    out[0] = (forward + spin) / scale
    out[1] = (forward - spin) / scale


class StraightPolicy:
    """Drives at the goal: wheel speeds from the goal's bearing alone (``gain_per_rad`` 1/s per rad)."""

    def __init__(self, gain_per_rad: float = 2.0, v_max_cm_s: float = KHEPERA3.v_max_cm_s):
        require(locals())
        self.params = (float(gain_per_rad), float(v_max_cm_s), KHEPERA3.axle_length_cm / 2)
        self.wheel_limits_cm_s = (-float(v_max_cm_s), float(v_max_cm_s))

    def compiled(self):
        return straight_step, self.params, 1

    def __call__(self, obs):
        gain, v_max, half_axle = self.params
        bearing = np.asarray(obs["goal_bearing_rad"], dtype=np.float64)
        forward = v_max * np.maximum(np.cos(bearing), 0.0)
        spin = gain * bearing * half_axle
        scale = np.maximum(1.0, (forward + np.abs(spin)) / v_max)
        return (forward + spin) / scale, (forward - spin) / scale
