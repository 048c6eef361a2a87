"""Exact cone sensing: the nearest reflector inside a sensor's beam, computed per obstacle.

A beam is a sector (apex at the sensor, narrower than 180 degrees) between
two unit edge directions ``u1`` (clockwise edge) and ``u2``.  The sector is the
intersection of two half-planes, so its intersection with a convex obstacle is
convex, and the nearest point of that intersection to the apex is

- for a disc: the disc's own nearest point when that lies inside the sector,
  else the nearer of the two edge rays' first hits;
- for a segment (an arena wall, a box side): the point-segment distance to the
  part of the segment inside the sector (the segment clipped by both half-planes).

No ray fan, so no blind gaps between rays.  The ray fan
(``sim.sensors.sense`` with ``exact=False``) stays as the reference.
"""

from __future__ import annotations

import math

from numba import njit

from .raycast import INF, ray_circle


@njit(cache=True, inline="always", error_model="numpy")
def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


@njit(cache=True, inline="always", error_model="numpy")
def disc_in_sector(ox, oy, u1x, u1y, u2x, u2y, cx, cy, r):
    """Distance from the apex (ox, oy) to the part of the disc (cx, cy, r) inside the sector, inf if none."""
    vx = cx - ox
    vy = cy - oy
    dc = math.sqrt(vx * vx + vy * vy)
    if dc <= r:
        return 0.0
    if _cross(u1x, u1y, vx, vy) >= 0.0 and _cross(vx, vy, u2x, u2y) >= 0.0:
        return dc - r
    return min(ray_circle(ox, oy, u1x, u1y, cx, cy, r), ray_circle(ox, oy, u2x, u2y, cx, cy, r))


@njit(cache=True, inline="always", error_model="numpy")
def _clip(t0, t1, f0, df):
    """Narrow [t0, t1] to where f0 + t df >= 0."""
    if df > 0.0:
        t0 = max(t0, -f0 / df)
    elif df < 0.0:
        t1 = min(t1, -f0 / df)
    elif f0 < 0.0:
        t1 = -1.0
    return t0, t1


@njit(cache=True, inline="always", error_model="numpy")
def segment_in_sector(ox, oy, u1x, u1y, u2x, u2y, ax, ay, bx, by):
    """Distance from the apex to the part of the segment a-b inside the sector, inf if none."""
    px = ax - ox
    py = ay - oy
    ex = bx - ax
    ey = by - ay
    t0, t1 = _clip(0.0, 1.0, _cross(u1x, u1y, px, py), _cross(u1x, u1y, ex, ey))
    t0, t1 = _clip(t0, t1, _cross(px, py, u2x, u2y), _cross(ex, ey, u2x, u2y))
    if t0 > t1:
        return INF
    # nearest point of the clipped segment to the apex (the origin of p)
    ee = ex * ex + ey * ey
    t = -(px * ex + py * ey) / ee if ee > 0.0 else t0
    t = min(max(t, t0), t1)
    qx = px + t * ex
    qy = py + t * ey
    return math.sqrt(qx * qx + qy * qy)


@njit(cache=True, error_model="numpy")
def box_in_sector(ox, oy, u1x, u1y, u2x, u2y, box):
    """Distance to a rotated box (an extended box row: x, y, half width, half height, angle, cos, sin, ...)."""
    bx, by, hw, hh, cs, sn = box[0], box[1], box[2], box[3], box[5], box[6]
    px = (ox - bx) * cs + (oy - by) * sn
    py = -(ox - bx) * sn + (oy - by) * cs
    if abs(px) <= hw and abs(py) <= hh:
        return 0.0
    # corners (+w, +h), (-w, +h), (-w, -h), (+w, -h) in the arena frame
    wx, wy = hw * cs, hw * sn
    hx, hy = -hh * sn, hh * cs
    x0, y0 = bx + wx + hx, by + wy + hy
    x1, y1 = bx - wx + hx, by - wy + hy
    x2, y2 = bx - wx - hx, by - wy - hy
    x3, y3 = bx + wx - hx, by + wy - hy
    best = segment_in_sector(ox, oy, u1x, u1y, u2x, u2y, x0, y0, x1, y1)
    best = min(best, segment_in_sector(ox, oy, u1x, u1y, u2x, u2y, x1, y1, x2, y2))
    best = min(best, segment_in_sector(ox, oy, u1x, u1y, u2x, u2y, x2, y2, x3, y3))
    best = min(best, segment_in_sector(ox, oy, u1x, u1y, u2x, u2y, x3, y3, x0, y0))
    return best


@njit(cache=True, error_model="numpy")
def walls_in_sector(ox, oy, u1x, u1y, u2x, u2y, width, height):
    """Distance to the arena's walls enclosing [0, width] x [0, height]; a wall is tested only if the sector
    (narrower than 180 degrees, so between its edges) has directions toward it."""
    best = INF
    if min(u1y, u2y) < 0.0:
        best = min(best, segment_in_sector(ox, oy, u1x, u1y, u2x, u2y, 0.0, 0.0, width, 0.0))
    if max(u1x, u2x) > 0.0:
        best = min(best, segment_in_sector(ox, oy, u1x, u1y, u2x, u2y, width, 0.0, width, height))
    if max(u1y, u2y) > 0.0:
        best = min(best, segment_in_sector(ox, oy, u1x, u1y, u2x, u2y, width, height, 0.0, height))
    if min(u1x, u2x) < 0.0:
        best = min(best, segment_in_sector(ox, oy, u1x, u1y, u2x, u2y, 0.0, height, 0.0, 0.0))
    return best


@njit(cache=True, error_model="numpy")
def sector_nearest(ox, oy, u1x, u1y, u2x, u2y, circles, circle_idx, n_ci, boxes, box_idx, n_bi, width, height):
    """Nearest reflector inside the sector from the unit edge direction u1 counter-clockwise to u2.

    Only the circles ``circle_idx[:n_ci]`` and boxes ``box_idx[:n_bi]`` are tested (a sensor's culled subset).
    """
    best = walls_in_sector(ox, oy, u1x, u1y, u2x, u2y, width, height)
    for j in range(n_ci):
        c = circles[circle_idx[j]]
        best = min(best, disc_in_sector(ox, oy, u1x, u1y, u2x, u2y, c[0], c[1], c[2]))
    for j in range(n_bi):
        best = min(best, box_in_sector(ox, oy, u1x, u1y, u2x, u2y, boxes[box_idx[j]]))
    return best
