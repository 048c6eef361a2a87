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

from numba import njit

from ..observation import GOAL_BEARING, RANGES, X, Y
from .ranging import (
    STALL_ESCAPE,
    STALL_SIDE,
    STALL_SLOTS,
    CompiledStepPolicy,
    Ranging,
    khepera_ranging,
    require,
    stall_watch,
    steer,
)

MEMORY = STALL_SLOTS  # ranging.stall_watch's slots, from 0


class ApfParams(NamedTuple):
    """``ranging``: the sensors and wheels; the rest as :class:`ApfPolicy`."""

    ranging: Ranging
    k_rep: float
    influence_cm: float
    slow_cm: float
    window: int
    escape: int
    stall_cm: float


@njit(cache=True, error_model="numpy")
def _direction(bearing, ranges, memory, p):
    """The direction (rad, robot frame) to steer for and the nearest reading (cm); escaping advances."""
    g = p.ranging
    fx, fy = math.cos(bearing), math.sin(bearing)
    rx, ry = 0.0, 0.0
    nearest = math.inf
    for i in range(g.cos_h.shape[0]):
        r = max(ranges[i], 1.0)
        if r >= g.max_range[i]:
            continue  # no echo
        nearest = min(nearest, r)
        if r < p.influence_cm:
            m = p.k_rep * (p.influence_cm / r - 1.0)
            rx -= m * g.cos_h[i]
            ry -= m * g.sin_h[i]
    if memory[STALL_ESCAPE] > 0.0:  # escaping: the repulsion turned a quarter turn, so the robot slides along
        memory[STALL_ESCAPE] -= 1.0
        side = memory[STALL_SIDE]
        rx, ry = -side * ry, side * rx
        fx, fy = 0.5 * fx, 0.5 * fy
    return math.atan2(fy + ry, fx + rx), nearest


@njit(cache=True, error_model="numpy")
def apf_step(params, b, obs, memory, out):
    """Compiled form (``sim.closed_loop``, reading the ranges): ``params`` is :class:`ApfParams`."""
    stall_watch(obs[X], obs[Y], memory, 0, params.window, params.stall_cm, params.escape)
    phi, nearest = _direction(obs[GOAL_BEARING], obs[RANGES:], memory, params)
    out[0], out[1] = steer(phi, min(max(nearest / params.slow_cm, 0.3), 1.0), params.ranging)


class ApfPolicy(CompiledStepPolicy):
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
        require(locals())
        params = ApfParams(
            khepera_ranging(gain_per_rad),
            float(k_rep),
            float(influence_cm),
            float(slow_cm),
            int(round(window_s / dt_s)),
            int(round(escape_s / dt_s)),
            float(stall_cm),
        )
        super().__init__(apf_step, params, MEMORY)
