"""A local artificial potential field on the 14 range readings, with oscillation detection.

The goal pulls with unit force along its bearing; each sensor whose reading ``r`` lies within
``influence_cm`` pushes back along its own heading with ``k_rep (influence / r - 1)``.  The robot
steers for the resultant's direction (in place when it points behind) and slows near obstacles.
Such a field has local minima (an obstacle square across the way, a cup): every ``window_s`` the
robot compares its position with the one a window ago, and when it moved less than ``stall_cm``
it follows the obstacles' boundary for ``escape_s`` (the repulsion turned a quarter turn, on a
side that alternates at each escape) before heading for the goal again.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..robot import KHEPERA3

MEMORY = 5  # x and y a window ago, steps since, escape steps left, escape side (+1 left of the obstacle)


class ApfParams(NamedTuple):
    """``headings`` (S,) rad, the sensors' headings in the robot frame; ``max_range`` (S,) cm, their ranges (a
    reading there is no echo); the rest as :class:`ApfPolicy`."""

    headings: np.ndarray
    max_range: np.ndarray
    k_rep: float
    influence_cm: float
    gain: float
    v_max: float
    half_axle: float
    slow_cm: float
    window: int
    escape: int
    stall_cm: float


@njit(cache=True, error_model="numpy")
def _wheels(phi, nearest, p):
    """Wheel speeds (v_r, v_l) that steer for direction phi (rad, robot frame), slower near obstacles."""
    slow = min(max(nearest / p.slow_cm, 0.3), 1.0)
    forward = p.v_max * max(math.cos(phi), 0.0) * slow
    spin = p.gain * phi * p.half_axle
    scale = max(1.0, (forward + abs(spin)) / p.v_max)
    return (forward + spin) / scale, (forward - spin) / scale


@njit(cache=True, error_model="numpy")
def _direction(bearing, ranges, memory, p):
    """The direction (rad, robot frame) to steer for and the nearest reading (cm); escaping advances."""
    fx, fy = math.cos(bearing), math.sin(bearing)
    rx, ry = 0.0, 0.0
    nearest = math.inf
    for i in range(p.headings.shape[0]):
        r = max(ranges[i], 1.0)
        if r >= p.max_range[i]:
            continue  # no echo
        nearest = min(nearest, r)
        if r < p.influence_cm:
            m = p.k_rep * (p.influence_cm / r - 1.0)
            rx -= m * math.cos(p.headings[i])
            ry -= m * math.sin(p.headings[i])
    if memory[3] > 0.0:  # escaping: the repulsion turned a quarter turn, so the robot slides along
        memory[3] -= 1.0
        side = memory[4]
        rx, ry = -side * ry, side * rx
        fx, fy = 0.5 * fx, 0.5 * fy
    return math.atan2(fy + ry, fx + rx), nearest


@njit(cache=True, error_model="numpy")
def _watch(x, y, memory, p):
    """Every ``window`` steps: a stall (moved under ``stall_cm``) starts an escape on the other side."""
    memory[2] += 1.0
    if memory[2] >= p.window:
        if math.sqrt((x - memory[0]) ** 2 + (y - memory[1]) ** 2) < p.stall_cm and memory[3] <= 0.0:
            memory[3] = p.escape
            memory[4] = -1.0 if memory[4] > 0.0 else 1.0
        memory[0], memory[1], memory[2] = x, y, 0.0


@njit(cache=True, error_model="numpy")
def apf_step(params, b, obs, memory, out):
    """Compiled form (``sim.closed_loop``, reading the ranges): ``params`` is :class:`ApfParams`."""
    _watch(obs[5], obs[6], memory, params)
    phi, nearest = _direction(obs[3], obs[8:], memory, params)
    out[0], out[1] = _wheels(phi, nearest, params)


@njit(cache=True, error_model="numpy")
def _apf_all(params, bearing, ranges, x, y, memory, v_r, v_l):
    for b in range(bearing.shape[0]):
        _watch(x[b], y[b], memory[b], params)
        phi, nearest = _direction(bearing[b], ranges[b], memory[b], params)
        v_r[b], v_l[b] = _wheels(phi, nearest, params)


class ApfPolicy:
    """The potential field (module docstring), on the robot's full wheel range (it turns in place).

    ``k_rep``: repulsion per unit of (influence / reading - 1), against the goal's unit pull;
    ``influence_cm``: readings beyond it push nothing; ``gain_per_rad``: turn rate per rad of error;
    ``slow_cm``: full speed only when nothing is nearer; ``window_s``, ``stall_cm``, ``escape_s``: the
    oscillation watch and the boundary-following escape.  The defaults were set by hand on 30 arenas per
    level (suite seed 11, not the benchmark's): reached 26 sparse, 20 dense, 15 cluttered, 1 trap, with
    one collision in all.
    """

    def __init__(
        self,
        k_rep: float = 0.3,
        influence_cm: float = 30.0,
        gain_per_rad: float = 2.5,
        slow_cm: float = 40.0,
        window_s: float = 3.0,
        stall_cm: float = 8.0,
        escape_s: float = 4.0,
        dt_s: float = 0.1,
    ):
        v_max = KHEPERA3.v_max_cm_s
        self.params = ApfParams(
            KHEPERA3.sensor_headings_rad().astype(np.float64),
            np.array([s.max_range_cm for s in KHEPERA3.sensors], dtype=np.float64),
            float(k_rep),
            float(influence_cm),
            float(gain_per_rad),
            float(v_max),
            KHEPERA3.axle_length_cm / 2,
            float(slow_cm),
            int(round(window_s / dt_s)),
            int(round(escape_s / dt_s)),
            float(stall_cm),
        )
        self.wheel_limits_cm_s = (-float(v_max), float(v_max))
        self.memory = np.zeros((0, MEMORY))

    def compiled(self):
        return apf_step, self.params, MEMORY, True

    def reset(self, n_robots: int) -> None:
        self.memory = np.zeros((n_robots, MEMORY))

    def __call__(self, obs):
        bearing = np.asarray(obs["goal_bearing_rad"], dtype=np.float64).reshape(-1)
        if self.memory.shape[0] != bearing.shape[0]:
            self.reset(bearing.shape[0])
        v_r, v_l = np.empty_like(bearing), np.empty_like(bearing)
        _apf_all(
            self.params,
            bearing,
            np.ascontiguousarray(obs["ranges"], dtype=np.float64),
            np.asarray(obs["x_cm"], dtype=np.float64).reshape(-1),
            np.asarray(obs["y_cm"], dtype=np.float64).reshape(-1),
            self.memory,
            v_r,
            v_l,
        )
        return v_r, v_l
