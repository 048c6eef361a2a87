"""What the readings of the last few steps tell: which echo is a moving obstacle (an echo where the readings
of a moment ago saw nothing), and which command would run into an echo the present readings miss.

A sensor reads the nearest reflector in its cone, so a reading ``r`` certifies that the cone is empty up
to ``r`` from its apex.  A static obstacle can never later echo from inside a region once certified empty;
whatever does moved in.  The test holds whether the robot drives or turns (a turning robot sweeps its
cones, so range rates are no guide then): an echo is a **mover** when every point of its arc (the
reading's distance across the cone, where the reflector must lie) lies inside a cone of one of the last
``LAG`` steps, nearer than that cone's reading, or inside the robot's body of then.

Only the infrared sensors take part: noise-free and short (30 cm), they see what is about to hit; an
ultrasonic echo that drops out would read as empty space and make a static wall look as if it moved in.
A snapshot is ``x, y, cos heading, sin heading, goal distance`` then the ranges; the goal-aware reading
(an echo beyond the goal reads as none) certifies nothing beyond the goal.

The same snapshots guard a command (:func:`runs_into_echo`): the gaps between the infrared cones are wider
than a wall's end, so an echo one step's cones saw the next step's may miss.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..kinematic import move
from ..robot import KHEPERA3
from ..sensors import sensor_model

LAG = 10  # snapshots kept: the readings of the last LAG steps are compared with the new ones
ARC_POINTS = 5  # points across a cone's arc tested
TOLERANCE_CM = 0.2  # how far inside certified space a point must lie
GOAL_RADIUS_CM = 10.0  # the largest goal radius assumed where the goal-aware reading may have masked an echo
HEAD = 5  # a snapshot's values before its ranges


class Cones(NamedTuple):
    """The sensors the test watches and their cones, each (S,): ``watched`` True for the infrared sensors,
    ``half`` each cone's half angle (rad), ``cos_half`` its cosine."""

    watched: np.ndarray
    half: np.ndarray
    cos_half: np.ndarray


def infrared_cones() -> Cones:
    """The Khepera III's cones (``groups`` sensors), the infrared ones watched."""
    half = np.asarray(sensor_model("groups").half, dtype=np.float64)
    watched = np.array([s.kind == "infrared" for s in KHEPERA3.sensors])
    return Cones(watched, half, np.array([math.cos(h) for h in half]))


@njit(cache=True, inline="always", error_model="numpy")
def _certified(g, watched, cos_half, snap, px, py):
    """How far (cm) world point (px, py) lay inside space the snapshot ``snap`` saw empty (negative: not inside)."""
    x, y, ch, sh, goal_dist = snap[0], snap[1], snap[2], snap[3], snap[4]
    ranges = snap[HEAD:]
    dx, dy = px - x, py - y
    centre = math.sqrt(dx * dx + dy * dy)
    best = g.radius - centre  # the robot's own body of then
    for j in range(ranges.shape[0]):
        if not watched[j]:
            continue
        cj, sj = ch * g.cos_h[j] - sh * g.sin_h[j], sh * g.cos_h[j] + ch * g.sin_h[j]
        vx, vy = px - x - g.radius * cj, py - y - g.radius * sj
        d = math.sqrt(vx * vx + vy * vy)
        if vx * cj + vy * sj < d * cos_half[j]:
            continue
        # empty up to the reading, and no farther than the goal (the goal-aware reading masks echoes beyond it)
        empty = min(ranges[j], goal_dist - g.radius - GOAL_RADIUS_CM)
        best = max(best, empty - d)
    return best


@njit(cache=True, inline="always", error_model="numpy")
def across_cone(ox, oy, ci, si, r, offset):
    """The world point (cm) ``r`` cm from a cone's apex (ox, oy) along its axis (cos ci, sin si) turned by
    ``offset`` rad: where across its arc a reading of ``r`` may have come from."""
    co, so = math.cos(offset), math.sin(offset)
    return ox + r * (ci * co - si * so), oy + r * (si * co + ci * so)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def mover_echo(g, cones, ranges, x, y, heading, snaps, ticks):
    """The nearest echo that moved in since one of the snapshots (module docstring).

    ``snaps`` (LAG, HEAD + S): step ``t`` wrote row ``t % LAG``; ``ticks`` the steps taken so far (rows not yet
    written are skipped).  Returns (reading cm, direction rad in the robot frame); reading inf when none did.
    """
    best, angle = math.inf, 0.0
    ch, sh = math.cos(heading), math.sin(heading)
    watched, half, cos_half = cones
    for i in range(ranges.shape[0]):
        r = ranges[i]
        if not watched[i] or r >= g.max_range[i] or r >= best:
            continue
        ci, si = ch * g.cos_h[i] - sh * g.sin_h[i], sh * g.cos_h[i] + ch * g.sin_h[i]
        ox, oy = x + g.radius * ci, y + g.radius * si
        # bit ``row`` set: the arc points tested so far all lie in space that snapshot saw empty
        inside = (1 << min(ticks, snaps.shape[0])) - 1
        for k in range(ARC_POINTS):
            px, py = across_cone(ox, oy, ci, si, r, half[i] * (2.0 * k / (ARC_POINTS - 1) - 1.0))
            for row in range(min(ticks, snaps.shape[0])):
                if inside >> row & 1 and _certified(g, watched, cos_half, snaps[row], px, py) < TOLERANCE_CM:
                    inside &= ~(1 << row)
            if inside == 0:
                break
        if inside != 0:
            best, angle = r, math.atan2(g.sin_h[i], g.cos_h[i])
    return best, angle


@njit(cache=True, inline="always", error_model="numpy")
def take_snapshot(snap, ranges, x, y, heading, goal_dist):
    """Write the pose, the goal distance and the ranges into ``snap`` (HEAD + S,)."""
    snap[0], snap[1], snap[2], snap[3], snap[4] = x, y, math.cos(heading), math.sin(heading), goal_dist
    snap[HEAD:] = ranges


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def runs_into_echo(g, cones, snaps, ticks, x, y, heading, v_r, v_l, dt_s, ahead, clearance_cm):
    """Whether wheels (v_r, v_l) cm/s held for ``len(ahead)`` steps of ``dt_s`` bring the robot's body nearer
    than ``clearance_cm`` to an infrared echo of the snapshots (the last LAG steps' readings, this one's too),
    and nearer than it is now.  An echo counts at its cone's axis and both edges: the reflector lies somewhere
    across it.  ``ahead`` (steps, 3) scratch: the robot's poses after each step (sim.kinematic.move's arc)."""
    steps = ahead.shape[0]
    for n in range(steps):
        ahead[n, 0], ahead[n, 1], ahead[n, 2] = x, y, heading
        move(ahead, n, v_r, v_l, (n + 1) * dt_s, 2.0 * g.half_axle)
    reach = g.radius + clearance_cm + abs(0.5 * (v_r + v_l)) * dt_s * steps
    watched, half, _ = cones
    for row in range(min(ticks, snaps.shape[0])):
        snap = snaps[row]
        sx, sy, ch, sh = snap[0], snap[1], snap[2], snap[3]
        for i in range(snap.shape[0] - HEAD):
            r = snap[HEAD + i]
            if not watched[i] or r >= g.max_range[i]:
                continue
            ci, si = ch * g.cos_h[i] - sh * g.sin_h[i], sh * g.cos_h[i] + ch * g.sin_h[i]
            ox, oy = sx + g.radius * ci, sy + g.radius * si
            for k in range(3):
                px, py = across_cone(ox, oy, ci, si, r, half[i] * (k - 1.0))
                now = math.sqrt((px - x) ** 2 + (py - y) ** 2)
                if now > reach:
                    continue
                for n in range(steps):
                    d = math.sqrt((px - ahead[n, 0]) ** 2 + (py - ahead[n, 1]) ** 2)
                    if d < g.radius + clearance_cm and d < now:
                        return True
    return False
