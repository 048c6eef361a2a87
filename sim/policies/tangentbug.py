"""TangentBug on the 14 range readings: head for the free point that promises the shortest way, follow the
boundary out of local minima.

Motion to goal: with the corridor to the goal free, the robot drives at it.  Otherwise it looks along
24 directions around the goal's bearing, each as far as the readings leave a corridor free (at most
``look_cm``), and heads for the end point O that minimises the heuristic distance |xO| + |O goal|.
When that heuristic has grown for ``worse_s`` running, or the goal has come no nearer for six
times as long, the robot sits in a local minimum: it
follows the boundary, turning along the nearest echo's tangent that points more toward the goal, and
keeps ``d_followed``, the least goal distance seen while following.  It leaves the boundary when the
free corridor toward the goal ends closer to it than that (``d_reach < d_followed - leave_margin_cm``),
and declares the goal unreachable when it comes back to where it started following a second time (the
first time it turns and follows the other way).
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
    khepera_ranging,
    nearest_echo,
    nearest_on_side,
    require,
    require_following,
    seen_free,
    steer,
    wrap,
)

# memory slots
MODE, BEST_H, WORSE, D_FOLLOWED, FOLLOW_X, FOLLOW_Y, AWAY, SIDE, STEPS, BEST_DIST, IDLE, LAPS = range(12)
MEMORY = 12
TO_GOAL, FOLLOWING = 0.0, 1.0
DIRECTIONS = 24


class TangentBugParams(NamedTuple):
    """``ranging``: the sensors and wheels; the rest as :class:`TangentBugPolicy` (cm, steps)."""

    ranging: Ranging
    look_cm: float
    margin_cm: float
    worse_steps: int
    want_cm: float
    lost_cm: float
    leave_margin_cm: float
    home_cm: float
    min_follow: int


@njit(cache=True, inline="always", error_model="numpy")
def _best_direction(p, ranges, bearing, goal_dist):
    """The direction (rad, robot frame) whose free end point O minimises |xO| + |O goal|, and that sum (cm)."""
    g = p.ranging
    gx, gy = goal_dist * math.cos(bearing), goal_dist * math.sin(bearing)
    best, best_h = bearing, math.inf
    for j in range(DIRECTIONS):
        theta = bearing + (j - DIRECTIONS // 2 + 1) * (2.0 * math.pi / DIRECTIONS)
        free = free_distance(g, ranges, theta, g.radius + p.margin_cm, min(p.look_cm, goal_dist))
        if free < 2.0 * p.margin_cm:
            continue
        ox, oy = free * math.cos(theta), free * math.sin(theta)
        h = free + math.sqrt((gx - ox) ** 2 + (gy - oy) ** 2)
        if h < best_h:
            best, best_h = theta, h
    return wrap(best), best_h


@njit(cache=True, error_model="numpy")
def tangentbug_step(p, b, obs, m, out):
    """Compiled form (``sim.closed_loop``, reading the ranges): ``p`` is :class:`TangentBugParams`, ``m`` the
    memory row (the slots above, zero at the start)."""
    g = p.ranging
    x, y, bearing, goal_dist = obs[X], obs[Y], obs[GOAL_BEARING], obs[GOAL_DISTANCE]
    ranges = obs[RANGES:]
    to_goal = free_distance(g, ranges, bearing, g.radius + p.margin_cm, min(p.look_cm, goal_dist))
    m[STEPS] += 1.0
    if m[MODE] == TO_GOAL:
        if to_goal >= min(p.look_cm, goal_dist):  # nothing in the way as far as the readings tell
            theta, h = bearing, goal_dist
        else:
            theta, h = _best_direction(p, ranges, bearing, goal_dist)
        if m[STEPS] > 1.0 and h > m[BEST_H] + 1.0:
            m[WORSE] += 1.0
        else:
            m[WORSE] = 0.0
            m[BEST_H] = h if m[STEPS] <= 1.0 else min(m[BEST_H], h)
        if m[STEPS] <= 1.0 or goal_dist < m[BEST_DIST] - 1.0:
            m[BEST_DIST], m[IDLE] = goal_dist, 0.0
        else:
            m[IDLE] += 1.0  # dithering in front of an obstacle is a local minimum too
        if m[WORSE] < p.worse_steps and m[IDLE] < 6 * p.worse_steps:
            reading, _ = nearest_echo(g, ranges)
            out[0], out[1] = steer(theta, min(max(reading / 20.0, 0.4), 1.0), g)
            return
        reading, angle = nearest_echo(g, ranges)  # a local minimum: follow the boundary toward the goal
        left, right = wrap(angle - 0.5 * math.pi), wrap(angle + 0.5 * math.pi)
        m[SIDE] = 1.0 if abs(wrap(left - bearing)) <= abs(wrap(right - bearing)) else -1.0
        m[MODE], m[STEPS], m[D_FOLLOWED], m[FOLLOW_X], m[FOLLOW_Y] = FOLLOWING, 0.0, goal_dist, x, y
        m[AWAY], m[LAPS] = 0.0, 0.0
    m[D_FOLLOWED] = min(m[D_FOLLOWED], goal_dist)
    from_start = math.sqrt((x - m[FOLLOW_X]) ** 2 + (y - m[FOLLOW_Y]) ** 2)
    if from_start > 3.0 * p.home_cm:
        m[AWAY] = 1.0
    elif m[AWAY] > 0.0 and from_start < p.home_cm:  # all the way round
        if m[LAPS] > 0.0:  # both ways
            out[2] = 1.0
            return
        m[LAPS], m[SIDE], m[AWAY] = 1.0, -m[SIDE], 0.0  # the readings may have missed a way out: the other way
    reach = min(to_goal, seen_free(g, ranges, bearing, 0.45))  # only what a sensor looking that way confirms
    if m[STEPS] > p.min_follow and reach > 2.0 * p.margin_cm and goal_dist - reach < m[D_FOLLOWED] - p.leave_margin_cm:
        m[MODE], m[WORSE], m[STEPS] = TO_GOAL, 0.0, 0.0  # BEST_H and BEST_DIST start afresh
        out[0], out[1] = steer(bearing, 1.0, g)
        return
    reading, angle = nearest_on_side(g, ranges, m[SIDE], p.want_cm)
    out[0], out[1] = follow(reading, angle, m[SIDE], p.want_cm, p.lost_cm, g)


class TangentBugPolicy(CompiledStepPolicy):
    """TangentBug (module docstring) on the robot's full wheel range.

    ``look_cm``: how far ahead the readings are trusted to say a corridor is free; ``margin_cm``: the
    corridor's clearance beyond the robot's radius; ``worse_s``: how long the heuristic may grow before
    the robot calls it a local minimum; ``want_cm``, ``lost_cm``, ``home_cm``: the boundary following as in
    :class:`sim.policies.Bug2Policy`; ``leave_margin_cm``: how much nearer than ``d_followed`` the reachable
    point must lie, after at least ``min_follow_s`` of following (sooner, it flips between the two modes
    near clusters).  Back where it began following it turns and follows the other way once (the readings
    may have missed a way out), then gives up.
    """

    def __init__(
        self,
        look_cm: float = 60.0,
        margin_cm: float = 3.0,
        worse_s: float = 0.5,
        want_cm: float = 7.0,
        lost_cm: float = 17.0,
        leave_margin_cm: float = 10.0,
        home_cm: float = 8.0,
        min_follow_s: float = 3.0,
        gain_per_rad: float = 2.5,
        dt_s: float = 0.1,
    ):
        require(locals())
        require_following(want_cm, lost_cm)
        params = TangentBugParams(
            khepera_ranging(gain_per_rad),
            float(look_cm),
            float(margin_cm),
            int(round(worse_s / dt_s)),
            float(want_cm),
            float(lost_cm),
            float(leave_margin_cm),
            float(home_cm),
            int(round(min_follow_s / dt_s)),
        )
        super().__init__(tangentbug_step, params, MEMORY)
