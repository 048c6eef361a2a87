"""Bug2 on the 14 range readings: drive the M-line (start to goal), follow the boundary around what blocks it.

The robot turns toward the goal and drives at it until an echo stands in its corridor within
``hit_cm``: the hit point.  It then follows the boundary, keeping it on the side the echo was on
(``sim.policies.ranging.follow``), and leaves it where it crosses the M-line again closer to the goal
than the hit point by ``leave_margin_cm``, with the corridor toward the goal free.  Back at the hit
point without such a crossing it has been all the way round: it declares the goal unreachable.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit

from ..observation import GOAL_BEARING, GOAL_DISTANCE, RANGES, X, Y
from .ranging import (
    CompiledStepPolicy,
    Ranging,
    follow,
    free_distance,
    goal_position,
    khepera_ranging,
    nearest_echo,
    nearest_on_side,
    require,
    require_following,
    steer,
)

# memory slots
STARTED, START_X, START_Y, GOAL_X, GOAL_Y, MODE, HIT_X, HIT_Y, HIT_DIST, AWAY, SIDE, LINE, STEPS = range(13)
MEMORY = 13
TO_GOAL, FOLLOWING = 0.0, 1.0


class Bug2Params(NamedTuple):
    """``ranging``: the sensors and wheels; the rest as :class:`Bug2Policy` (cm, steps)."""

    ranging: Ranging
    hit_cm: float
    want_cm: float
    lost_cm: float
    leave_margin_cm: float
    home_cm: float
    min_follow: int


@njit(cache=True, error_model="numpy")
def _line_offset(x, y, m):
    """Signed distance (cm) of (x, y) from the M-line, positive left of the start-to-goal direction."""
    dx, dy = m[GOAL_X] - m[START_X], m[GOAL_Y] - m[START_Y]
    return (dx * (y - m[START_Y]) - dy * (x - m[START_X])) / max(math.sqrt(dx * dx + dy * dy), 1e-9)


@njit(cache=True, error_model="numpy")
def bug2_step(p, b, obs, m, out):
    """Compiled form (``sim.closed_loop``, reading the ranges): ``p`` is :class:`Bug2Params`, ``m`` the
    memory row (the slots above)."""
    g = p.ranging
    x, y, bearing, goal_dist = obs[X], obs[Y], obs[GOAL_BEARING], obs[GOAL_DISTANCE]
    ranges = obs[RANGES:]
    if m[STARTED] == 0.0:
        m[STARTED], m[START_X], m[START_Y] = 1.0, x, y
        m[GOAL_X], m[GOAL_Y] = goal_position(obs)
    offset = _line_offset(x, y, m)
    m[STEPS] += 1.0
    if m[MODE] == TO_GOAL:
        ahead = free_distance(g, ranges, 0.0, g.radius + 1.0, math.inf)
        if abs(bearing) < 0.35 and ahead < p.hit_cm:  # blocked on the way: the hit point
            reading, angle = nearest_echo(g, ranges)
            m[MODE], m[HIT_X], m[HIT_Y], m[HIT_DIST] = FOLLOWING, x, y, goal_dist
            m[AWAY], m[STEPS] = 0.0, 0.0
            m[SIDE] = 1.0 if angle > 0.0 else -1.0  # keep it on the side it lies on
        else:
            out[0], out[1] = steer(bearing, 1.0, g)
            m[LINE] = offset
            return
    from_hit = math.sqrt((x - m[HIT_X]) ** 2 + (y - m[HIT_Y]) ** 2)
    if from_hit > 3.0 * p.home_cm:
        m[AWAY] = 1.0
    elif m[AWAY] > 0.0 and from_hit < p.home_cm:  # all the way round
        out[2] = 1.0
        return
    crossed = offset == 0.0 or (offset > 0.0) != (m[LINE] > 0.0)
    m[LINE] = offset
    if (
        crossed
        and m[STEPS] > p.min_follow
        and goal_dist < m[HIT_DIST] - p.leave_margin_cm
        and free_distance(g, ranges, bearing, g.radius + 1.0, math.inf) > p.hit_cm
    ):
        m[MODE] = TO_GOAL
        out[0], out[1] = steer(bearing, 1.0, g)
        return
    reading, angle = nearest_on_side(g, ranges, m[SIDE], p.want_cm)
    out[0], out[1] = follow(reading, angle, m[SIDE], p.want_cm, p.lost_cm, g)


class Bug2Policy(CompiledStepPolicy):
    """Bug2 (module docstring) on the robot's full wheel range.

    ``hit_cm``: how near (from the surface) an echo in the corridor ahead makes a hit point;
    ``want_cm``, ``lost_cm``: the boundary-following distance, and how far the nearest echo may be before
    the boundary counts as lost (a corner to go round); ``leave_margin_cm``: how much closer to the goal
    than the hit point the M-line must be met again; ``home_cm``: within it of the hit point, after going
    three times as far from it, the robot has been all the way round; ``min_follow_s``: how long it follows
    before it may leave at the M-line (at once, it would leave where it hit); ``dt_s``: the control step.
    """

    def __init__(
        self,
        hit_cm: float = 10.0,
        want_cm: float = 7.0,
        lost_cm: float = 17.0,
        leave_margin_cm: float = 5.0,
        home_cm: float = 8.0,
        gain_per_rad: float = 2.5,
        min_follow_s: float = 0.5,
        dt_s: float = 0.1,
    ):
        require(locals())
        require_following(want_cm, lost_cm)
        params = Bug2Params(
            khepera_ranging(gain_per_rad),
            float(hit_cm),
            float(want_cm),
            float(lost_cm),
            float(leave_margin_cm),
            float(home_cm),
            int(round(min_follow_s / dt_s)),
        )
        super().__init__(bug2_step, params, MEMORY)
