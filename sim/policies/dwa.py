"""The dynamic window approach on the 14 range readings, with a stuck recovery.

Each step the robot scores the wheel speeds it can reach within one step from its last command
(``accel_cm_s2`` per wheel, inside the wheels' range): a ``samples`` x ``samples`` grid, each driven
for ``horizon_s`` from the current pose.  A sample whose path comes within ``margin_cm`` of an
obstacle point is not admissible; the others score ``heading`` (how well the path's end faces the
goal) + ``progress`` (how much nearer the goal it ends) + ``clearance`` (the least clearance on it,
up to 30 cm) + ``velocity`` (its forward speed).
The obstacle points are the echoes of the last few readings in odometry coordinates (the robot has
no map): the newest ``snapshots`` sets, one taken every ``every`` steps.  When the robot has moved
under ``stall_cm`` in ``window_s`` it heads a quarter turn off the goal for ``escape_s`` (on a side
that alternates at each escape), then for the goal again.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..observation import GOAL_BEARING, GOAL_DISTANCE, HEADING, RANGES, X, Y
from .ranging import CompiledStepPolicy, Ranging, khepera_ranging, require, stall_watch, wrap

# memory slots (WATCH_X ... ESCAPE_SIDE: ranging.stall_watch's); the obstacle points follow: snapshots x S x (x, y)
V_R, V_L, WATCH_X, WATCH_Y, WATCH_STEPS, ESCAPE, ESCAPE_SIDE, TAKEN, STEPS = range(9)
POINTS = 9
SUBSTEPS = 10
FAR = 1e9


class DwaParams(NamedTuple):
    """``ranging``: the sensors and wheels; ``dv`` (cm/s) the reachable change of a wheel's speed in one
    step; ``dt`` (s) the control step; the rest as :class:`DwaPolicy`."""

    ranging: Ranging
    dv: float
    dt: float
    samples: int
    horizon: float
    margin_cm: float
    heading: float
    progress: float
    clearance: float
    velocity: float
    snapshots: int
    every: int
    window: int
    escape: int
    stall_cm: float


@njit(cache=True, inline="always", error_model="numpy")
def _remember(p, obs, m):
    """Every ``every`` steps, the echoes of this reading (world coordinates) replace the oldest set."""
    g = p.ranging
    S = g.cos_h.shape[0]
    if int(m[STEPS]) % p.every != 0:
        return
    base = POINTS + (int(m[TAKEN]) % p.snapshots) * S * 2
    m[TAKEN] += 1.0
    x, y, heading = obs[X], obs[Y], obs[HEADING]
    c, s = math.cos(heading), math.sin(heading)
    for i in range(S):
        r = obs[RANGES + i]
        if r < g.max_range[i]:
            r += g.radius
            m[base + 2 * i] = x + r * (c * g.cos_h[i] - s * g.sin_h[i])
            m[base + 2 * i + 1] = y + r * (s * g.cos_h[i] + c * g.sin_h[i])
        else:
            m[base + 2 * i], m[base + 2 * i + 1] = FAR, FAR


@njit(cache=True, error_model="numpy")
def _path_score(p, x, y, heading, v_r, v_l, goal_x, goal_y, goal_dist, near, n_near):
    """The sample's score (-inf: not admissible) and least clearance (cm) on the path of wheel speeds
    (v_r, v_l) from the pose."""
    g = p.ranging
    h = p.horizon / SUBSTEPS
    v, w = 0.5 * (v_r + v_l), (v_r - v_l) / (2.0 * g.half_axle)
    least = math.inf
    for _k in range(SUBSTEPS):
        x += v * math.cos(heading + 0.5 * w * h) * h
        y += v * math.sin(heading + 0.5 * w * h) * h
        heading += w * h
        for j in range(n_near):
            d = (near[j, 0] - x) ** 2 + (near[j, 1] - y) ** 2
            least = min(least, d)
    clear = math.sqrt(least) - g.radius
    if clear < p.margin_cm:
        return -math.inf, clear
    facing = 1.0 - abs(wrap(math.atan2(goal_y - y, goal_x - x) - heading)) / math.pi
    closer = (goal_dist - math.sqrt((goal_x - x) ** 2 + (goal_y - y) ** 2)) / (g.v_max * p.horizon)
    score = p.heading * facing + p.progress * closer + p.clearance * min(clear, 30.0) / 30.0 + p.velocity * v / g.v_max
    return score, clear


@njit(cache=True, inline="always", error_model="numpy")
def _near_points(p, x, y, m, near):
    """The remembered points within the horizon's reach of the robot, copied into ``near``; their count."""
    g = p.ranging
    reach = (g.v_max * p.horizon + g.radius + 30.0) ** 2
    n = 0
    for k in range(min(int(m[TAKEN]), p.snapshots) * g.cos_h.shape[0]):
        px, py = m[POINTS + 2 * k], m[POINTS + 2 * k + 1]
        if (px - x) ** 2 + (py - y) ** 2 < reach:
            near[n, 0], near[n, 1] = px, py
            n += 1
    return n


@njit(cache=True, error_model="numpy")
def dwa_step(p, b, obs, m, out):
    """Compiled form (``sim.closed_loop``, reading the ranges): ``p`` is :class:`DwaParams`, ``m`` the memory
    row (the slots above, then the obstacle points)."""
    g = p.ranging
    x, y, heading = obs[X], obs[Y], obs[HEADING]
    bearing, goal_dist = obs[GOAL_BEARING], obs[GOAL_DISTANCE]
    if m[STEPS] == 0.0:
        m[WATCH_X], m[WATCH_Y] = x, y
    _remember(p, obs, m)
    m[STEPS] += 1.0
    stall_watch(x, y, m, WATCH_X, p.window, p.stall_cm, p.escape)
    aim = heading + bearing
    if m[ESCAPE] > 0.0:  # stuck: a quarter turn off the goal for a while
        m[ESCAPE] -= 1.0
        aim += m[ESCAPE_SIDE] * 0.5 * math.pi
    goal_x, goal_y = x + goal_dist * math.cos(aim), y + goal_dist * math.sin(aim)
    near = np.empty((p.snapshots * g.cos_h.shape[0], 2))
    n_near = _near_points(p, x, y, m, near)
    best, best_r, best_l = -math.inf, m[V_R], m[V_L]
    safest, safe_r, safe_l = -math.inf, m[V_R], m[V_L]
    for i in range(p.samples):
        v_r = m[V_R] + p.dv * (2.0 * i / (p.samples - 1) - 1.0)
        if v_r < -g.v_max or v_r > g.v_max:
            continue
        for j in range(p.samples):
            v_l = m[V_L] + p.dv * (2.0 * j / (p.samples - 1) - 1.0)
            if v_l < -g.v_max or v_l > g.v_max:
                continue
            score, clear = _path_score(p, x, y, heading, v_r, v_l, goal_x, goal_y, goal_dist, near, n_near)
            if score > best:
                best, best_r, best_l = score, v_r, v_l
            if clear > safest:
                safest, safe_r, safe_l = clear, v_r, v_l
    if best == -math.inf:  # nothing admissible: the sample that keeps farthest off
        best_r, best_l = safe_r, safe_l
    m[V_R], m[V_L] = best_r, best_l
    out[0], out[1] = best_r, best_l


class DwaPolicy(CompiledStepPolicy):
    """The dynamic window approach (module docstring) on the robot's full wheel range.

    ``accel_cm_s2``: each wheel's acceleration limit; ``samples``: the grid's side; ``horizon_s``: how long
    each sample is driven; ``margin_cm``: the least admissible clearance; ``heading``, ``progress``,
    ``clearance``, ``velocity``: the objective's weights (set by hand on 30 arenas per level, suite seed 11,
    not the benchmark's: reached 26 dense, 24 cluttered, 29 sparse, no collision); ``snapshots``, ``every``:
    how many sets of echoes are remembered,
    one each ``every`` steps; ``window_s``, ``stall_cm``, ``escape_s``: the stuck recovery.
    """

    def __init__(
        self,
        accel_cm_s2: float = 40.0,
        samples: int = 7,
        horizon_s: float = 2.0,
        margin_cm: float = 1.0,
        heading: float = 0.5,
        progress: float = 1.5,
        clearance: float = 0.6,
        velocity: float = 0.4,
        snapshots: int = 6,
        every: int = 3,
        window_s: float = 3.0,
        stall_cm: float = 8.0,
        escape_s: float = 3.0,
        dt_s: float = 0.1,
        gain_per_rad: float = 2.5,
    ):
        require(locals(), at_least_zero=("heading", "progress", "clearance", "velocity", "margin_cm"))
        params = DwaParams(
            khepera_ranging(gain_per_rad),
            float(accel_cm_s2) * dt_s,
            float(dt_s),
            int(samples),
            float(horizon_s),
            float(margin_cm),
            float(heading),
            float(progress),
            float(clearance),
            float(velocity),
            int(snapshots),
            int(every),
            int(round(window_s / dt_s)),
            int(round(escape_s / dt_s)),
            float(stall_cm),
        )
        super().__init__(dwa_step, params, POINTS + int(snapshots) * len(params.ranging.cos_h) * 2)

    def window(self, memory_row):
        """The wheel speeds (v_r, v_l) reachable at the next step from a memory row: ((low, high), (low, high))."""
        g, dv = self.params.ranging, self.params.dv
        return tuple((max(memory_row[k] - dv, -g.v_max), min(memory_row[k] + dv, g.v_max)) for k in (V_R, V_L))
