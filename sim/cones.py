"""Exact cone sensing: the nearest reflector inside a sensor's beam, computed per obstacle.

A beam is a sector (apex at the sensor, narrower than 180 degrees) between
two unit edge directions ``u1`` (clockwise edge) and ``u2``.  The sector is the
intersection of two half-planes, so its intersection with a convex obstacle is
convex, and the nearest point of that intersection to the apex is

- for a disc: the disc's own nearest point when that lies inside the sector,
  else the nearer of the two edge rays' first hits;
- for a segment (a box side): the point-segment distance to the part of the
  segment inside the sector (the segment clipped by both half-planes); only a
  box's sides that face the apex can hold its nearest point;
- for the arena's walls, seen from inside: the nearer of the edge rays' hits and
  the perpendicular foot on each wall whose normal direction lies in the sector.

:func:`sector_nearest` tests every obstacle and is the reference;
:func:`cone_nearest` gives the same reading with two culls that skip most
obstacles before any square root: a disc (or a box's bounding disc) wholly
outside either half-plane, and one that cannot come nearer than the best
reading so far or than ``bound`` (beyond it the reading is not used).

No ray fan, so no blind gaps between rays.  The ray fan
(``sim.sensors.sense`` with ``exact=False``) stays as the reference.
"""

from __future__ import annotations

import math

from numba import njit

from .raycast import INF, ray_circle, ray_walls


@njit(cache=True, error_model="numpy")
def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, inline="always", error_model="numpy")
def box_in_sector(ox, oy, u1x, u1y, u2x, u2y, bx, by, hw, hh, cs, sn):
    """Distance to the box centred at (bx, by) with half sizes hw, hh, turned by the angle of cosine cs, sine sn.

    Worked in the box's frame, where its sides are axis-parallel; only the sides facing the apex are tested.
    """
    px = (ox - bx) * cs + (oy - by) * sn
    py = -(ox - bx) * sn + (oy - by) * cs
    if abs(px) <= hw and abs(py) <= hh:
        return 0.0
    a1x, a1y = u1x * cs + u1y * sn, -u1x * sn + u1y * cs
    a2x, a2y = u2x * cs + u2y * sn, -u2x * sn + u2y * cs
    best = INF
    for side in range(2):  # the x side, then the y side, each if it faces the apex (one inlined copy)
        if side == 0 and abs(px) > hw:
            sx = hw if px > 0.0 else -hw
            ax, ay, bx, by = sx, -hh, sx, hh
        elif side == 1 and abs(py) > hh:
            sy = hh if py > 0.0 else -hh
            ax, ay, bx, by = -hw, sy, hw, sy
        else:
            continue
        best = min(best, segment_in_sector(px, py, a1x, a1y, a2x, a2y, ax, ay, bx, by))
    return best


@njit(cache=True, inline="always", error_model="numpy")
def box_row_in_sector(ox, oy, u1x, u1y, u2x, u2y, boxes, k):
    """:func:`box_in_sector` of row k of extended boxes (``sim.raycast.extend_boxes``)."""
    b = boxes[k]
    return box_in_sector(ox, oy, u1x, u1y, u2x, u2y, b[0], b[1], b[2], b[3], b[5], b[6])


@njit(cache=True, inline="always", error_model="numpy")
def walls_in_sector(ox, oy, u1x, u1y, u2x, u2y, width, height, bound=INF):
    """Distance to the arena's walls enclosing [0, width] x [0, height] (0 from outside them); any value above
    ``bound`` when they lie beyond it.

    Seen from inside, the walls' part in the sector is a polyline whose nearest point is an edge ray's hit or
    the foot of the perpendicular on a wall whose outward normal lies in the sector.  A wall the sector does not
    face lies no nearer than one it does, so the feet bound the reading from below before any ray is cast.
    """
    if ox <= 0.0 or oy <= 0.0 or ox >= width or oy >= height:
        return 0.0
    # the sector faces the wall of outward normal n when some direction in it has a positive component along n
    near = INF
    if max(u1x, u2x) > 0.0:
        near = min(near, width - ox)
    if min(u1x, u2x) < 0.0:
        near = min(near, ox)
    if max(u1y, u2y) > 0.0:
        near = min(near, height - oy)
    if min(u1y, u2y) < 0.0:
        near = min(near, oy)
    if near > bound:
        return near
    best = min(ray_walls(ox, oy, u1x, u1y, width, height), ray_walls(ox, oy, u2x, u2y, width, height))
    # the normal (nx, ny) lies in the sector when cross(u1, n) >= 0 and cross(n, u2) >= 0
    if -u1y >= 0.0 and u2y >= 0.0:  # +x
        best = min(best, width - ox)
    if u1y >= 0.0 and -u2y >= 0.0:  # -x
        best = min(best, ox)
    if u1x >= 0.0 and -u2x >= 0.0:  # +y
        best = min(best, height - oy)
    if -u1x >= 0.0 and u2x >= 0.0:  # -y
        best = min(best, oy)
    return best


@njit(cache=True, error_model="numpy")
def _may_improve(vx, vy, rho, u1x, u1y, u2x, u2y, best):
    """Whether a disc of radius rho centred at v from the apex can meet the sector nearer than ``best``."""
    if _cross(u1x, u1y, vx, vy) < -rho or _cross(vx, vy, u2x, u2y) < -rho:
        return False  # wholly outside one of the two half-planes
    reach = best + rho
    return vx * vx + vy * vy <= reach * reach


@njit(cache=True, inline="always", error_model="numpy")
def nearest_first(px, py, reach, circles, n_circles, boxes, n_boxes, order, keys):
    """The obstacles whose bounding discs come within ``reach`` of the point (px, py), nearest first.

    Fills ``order`` with obstacle numbers (circle i as i, box i as ``n_circles + i``) and ``keys`` with the
    distances from the point to their bounding discs (cm); returns how many.  From an apex at most ``r`` from
    the point, an obstacle is at least its key less ``r`` away, so a search that has found a reading ``t``
    can stop at the first key beyond ``t + r``.
    """
    n = 0
    for i in range(n_circles + n_boxes):
        if i < n_circles:
            cx, cy, rho = circles[i, 0], circles[i, 1], circles[i, 2]
        else:
            cx, cy, rho = boxes[i - n_circles, 0], boxes[i - n_circles, 1], boxes[i - n_circles, 7]
        key = math.sqrt((cx - px) ** 2 + (cy - py) ** 2) - rho
        if key > reach:
            continue
        j = n  # insertion sort: a handful of obstacles
        while j > 0 and keys[j - 1] > key:
            keys[j] = keys[j - 1]
            order[j] = order[j - 1]
            j -= 1
        keys[j] = key
        order[j] = i
        n += 1
    return n


@njit(cache=True, inline="always", error_model="numpy")
def cone_nearest(ox, oy, u1x, u1y, u2x, u2y, bound, slack, circles, n_circles, boxes, order, keys, n, width, height):
    """Nearest reflector inside the sector from u1 counter-clockwise to u2; any value above ``bound`` when none
    is within it.

    The obstacles are the ``n`` listed by :func:`nearest_first` from a point at most ``slack`` from the apex.
    Equal to :func:`sector_nearest` whenever that is at most ``bound`` and the list holds every obstacle
    within it.
    """
    best = walls_in_sector(ox, oy, u1x, u1y, u2x, u2y, width, height, bound)
    limit = min(best, bound)  # what an obstacle must beat to matter
    j = 0
    while j < n and keys[j] - slack <= limit:  # past it, this one and every later one lie farther
        i = order[j]
        if i < n_circles:
            cx, cy, r = circles[i, 0], circles[i, 1], circles[i, 2]
            if _may_improve(cx - ox, cy - oy, r, u1x, u1y, u2x, u2y, limit):
                best = min(best, disc_in_sector(ox, oy, u1x, u1y, u2x, u2y, cx, cy, r))
        else:
            k = i - n_circles
            if _may_improve(boxes[k, 0] - ox, boxes[k, 1] - oy, boxes[k, 7], u1x, u1y, u2x, u2y, limit):
                best = min(best, box_row_in_sector(ox, oy, u1x, u1y, u2x, u2y, boxes, k))
        limit = min(limit, best)
        j += 1
    return best


@njit(cache=True, error_model="numpy")
def sector_nearest(ox, oy, u1x, u1y, u2x, u2y, circles, n_circles, boxes, n_boxes, width, height):
    """Nearest reflector inside the sector from u1 counter-clockwise to u2, every obstacle tested (the reference)."""
    best = walls_in_sector(ox, oy, u1x, u1y, u2x, u2y, width, height)
    for i in range(n_circles):
        best = min(best, disc_in_sector(ox, oy, u1x, u1y, u2x, u2y, circles[i, 0], circles[i, 1], circles[i, 2]))
    for i in range(n_boxes):
        best = min(best, box_row_in_sector(ox, oy, u1x, u1y, u2x, u2y, boxes, i))
    return best
