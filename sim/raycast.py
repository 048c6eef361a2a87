"""Ray casting and disc clearance against an arena's geometry (numba).

Hand-written because the kinematic backend casts tens of rays per robot per
step inside an optimiser, far more than shapely or PyBullet do at this cost.
``cast_rays_numpy`` is the plain NumPy reference the tests hold this to.

Geometry arrays (cm, rad): circles (Nc, 3) x, y, r; boxes (Nb, 5) x, y, half
width, half height, angle, which the kernels take extended by
:func:`extend_boxes` to (Nb, 8) with cos, sin and the circumradius; the
arena's walls enclose [0, W] x [0, H].  A ray starting inside an obstacle
hits it at distance 0.  Sensing casts each sensor's rays only against the
obstacles that :func:`in_cone` finds inside its cone (bounding circles).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

INF = math.inf


class ArenaArrays(NamedTuple):
    """A arenas' geometry packed for the kernels (cm).

    circles : (A, C, 3) x, y, r, static ones first, then the moving ones; n_circles : (A,) used rows.
    sizes : (A, 2) width, height.  goals : (A, 3) x, y, radius.
    box_row : (A,) int64, the row of the static boxes below that row ``a`` uses, so robots driving one
    arena share its boxes (:meth:`sim.kinematic.KinematicWorld.per_robot` copies only the circles).
    boxes : (G, X, 8) extended boxes (:func:`extend_boxes`) in their hierarchy's order (``sim.bvh``);
    n_boxes : (G,) used rows.  tree : None when no arena has a hierarchy, else ``sim.bvh.Hierarchies``; the
    kernels are compiled for each (``sim.bvh`` dispatches on its type), so arenas of a few boxes pay nothing.
    """

    circles: np.ndarray
    n_circles: np.ndarray
    sizes: np.ndarray
    goals: np.ndarray
    box_row: np.ndarray
    boxes: np.ndarray
    n_boxes: np.ndarray
    tree: object


@njit(cache=True, error_model="numpy")
def ray_circle(ox, oy, dx, dy, cx, cy, r):
    """Distance along the unit ray (o, d) to the circle, inf if it misses.

    Written without data-dependent branches (selects instead): whether a
    random ray hits is unpredictable, and mispredictions cost more than the sqrt.
    """
    fx = ox - cx
    fy = oy - cy
    c = fx * fx + fy * fy - r * r
    b = fx * dx + fy * dy
    disc = b * b - c
    t = -b - math.sqrt(max(disc, 0.0))
    t = t if (b < 0.0) & (disc >= 0.0) else INF
    return 0.0 if c <= 0.0 else t


def extend_boxes(boxes: np.ndarray) -> np.ndarray:
    """(Nb, 5) boxes -> (Nb, 8): x, y, half width, half height, angle, cos, sin, circumradius."""
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 5)
    return np.column_stack([boxes, np.cos(boxes[:, 4]), np.sin(boxes[:, 4]), np.hypot(boxes[:, 2], boxes[:, 3])])


@njit(cache=True, error_model="numpy")
def _slab(p, u, h, t_near, t_far):
    """Clip [t_near, t_far] to where p + t u lies in [-h, h]; t_near > t_far means empty."""
    if u == 0.0:
        if abs(p) > h:
            return INF, -INF
        return t_near, t_far
    inv = 1.0 / u
    t1 = (-h - p) * inv
    t2 = (h - p) * inv
    if t1 > t2:
        t1, t2 = t2, t1
    return max(t_near, t1), min(t_far, t2)


@njit(cache=True, error_model="numpy")
def ray_box(ox, oy, dx, dy, bx, by, hw, hh, cs, sn):
    """Distance along the unit ray to a rotated box (slab method in its frame)."""
    px = (ox - bx) * cs + (oy - by) * sn
    py = -(ox - bx) * sn + (oy - by) * cs
    if abs(px) <= hw and abs(py) <= hh:
        return 0.0
    ux = dx * cs + dy * sn
    uy = -dx * sn + dy * cs
    t_near, t_far = _slab(px, ux, hw, -INF, INF)
    t_near, t_far = _slab(py, uy, hh, t_near, t_far)
    if t_near > t_far or t_far < 0.0:
        return INF
    return max(t_near, 0.0)


@njit(cache=True, error_model="numpy")
def ray_walls(ox, oy, dx, dy, width, height):
    """Distance along the unit ray to the arena's enclosing walls (0 if outside); branch-free inside."""
    if ox <= 0.0 or oy <= 0.0 or ox >= width or oy >= height:
        return 0.0
    inv_x = 1.0 / dx  # +-inf for an axis-parallel ray: that wall pair then gives inf
    inv_y = 1.0 / dy
    return min(max((width - ox) * inv_x, -ox * inv_x), max((height - oy) * inv_y, -oy * inv_y))


@njit(cache=True, inline="always", error_model="numpy")
def cast_subset(ox, oy, dx, dy, circles, circle_idx, n_ci, boxes, box_idx, n_bi, width, height):
    """Nearest hit along the unit ray (o, d), cm, against the listed circles and
    (extended) boxes and the arena's walls."""
    t = ray_walls(ox, oy, dx, dy, width, height)
    for j in range(n_ci):
        i = circle_idx[j]
        t = min(t, ray_circle(ox, oy, dx, dy, circles[i, 0], circles[i, 1], circles[i, 2]))
    for j in range(n_bi):
        i = box_idx[j]
        # skip a box whose bounding circle lies behind the ray or beyond the nearest hit so far
        along = (boxes[i, 0] - ox) * dx + (boxes[i, 1] - oy) * dy
        if along + boxes[i, 7] < 0.0 or along - boxes[i, 7] > t:
            continue
        t = min(
            t, ray_box(ox, oy, dx, dy, boxes[i, 0], boxes[i, 1], boxes[i, 2], boxes[i, 3], boxes[i, 5], boxes[i, 6])
        )
    return t


@njit(cache=True, error_model="numpy")
def _disc_meets_cone(vx, vy, ax, ay, cos_half, sin_half, reach, rho):
    """Whether a disc (centre at v from the apex, radius rho) meets the cone of unit axis a,
    half-angle (cos, sin) and length reach.  Conservative by 1e-9 cm."""
    dist = math.sqrt(vx * vx + vy * vy)  # not math.hypot: a libm call, several times slower
    if dist - rho > reach:
        return False
    along = vx * ax + vy * ay
    perp = abs(vx * ay - vy * ax)
    outside = perp * cos_half - along * sin_half  # distance to the cone's edge line, > 0 outside
    if outside <= 0.0 and along >= 0.0:
        return True
    gap = outside if along * cos_half + perp * sin_half >= 0.0 else dist
    return gap <= rho + 1e-9


@njit(cache=True, inline="always", error_model="numpy")
def in_cone(ox, oy, ax, ay, cos_half, sin_half, reach, circles, n_circles, boxes, n_boxes, circle_idx, box_idx):
    """Indices of the obstacles (bounding circles for boxes) that meet a sensor's cone.

    The cone has its apex at (ox, oy), unit axis (ax, ay), the given half
    angle and length ``reach``; a ray inside it can hit no other obstacle.
    Fills ``circle_idx`` and ``box_idx``; returns their counts.
    """
    nc = 0
    for i in range(n_circles):
        if _disc_meets_cone(circles[i, 0] - ox, circles[i, 1] - oy, ax, ay, cos_half, sin_half, reach, circles[i, 2]):
            circle_idx[nc] = i
            nc += 1
    nb = 0
    for i in range(n_boxes):
        if _disc_meets_cone(boxes[i, 0] - ox, boxes[i, 1] - oy, ax, ay, cos_half, sin_half, reach, boxes[i, 7]):
            box_idx[nb] = i
            nb += 1
    return nc, nb


@njit(cache=True, error_model="numpy")
def _cast_rays(origins, angles, circles, boxes8, width, height, out):
    circle_idx = np.arange(circles.shape[0])
    box_idx = np.arange(boxes8.shape[0])
    for k in range(origins.shape[0]):
        out[k] = cast_subset(
            origins[k, 0],
            origins[k, 1],
            math.cos(angles[k]),
            math.sin(angles[k]),
            circles,
            circle_idx,
            circles.shape[0],
            boxes8,
            box_idx,
            boxes8.shape[0],
            width,
            height,
        )


def cast_rays(origins, angles, circles, boxes, width, height, out):
    """out[k] = nearest hit of ray k: origins (K, 2), angles (K,); boxes (Nb, 5)."""
    _cast_rays(
        np.ascontiguousarray(origins, dtype=np.float64),
        np.ascontiguousarray(angles, dtype=np.float64),
        np.ascontiguousarray(circles, dtype=np.float64).reshape(-1, 3),
        extend_boxes(boxes),
        float(width),
        float(height),
        out,
    )


@njit(cache=True, error_model="numpy")
def box_signed_distance(px, py, bx, by, hw, hh, cs, sn):
    lx = abs((px - bx) * cs + (py - by) * sn) - hw
    ly = abs(-(px - bx) * sn + (py - by) * cs) - hh
    return math.sqrt(max(lx, 0.0) ** 2 + max(ly, 0.0) ** 2) + min(max(lx, ly), 0.0)


@njit(cache=True, inline="always", error_model="numpy")
def clearance(px, py, circles, n_circles, boxes, n_boxes, width, height):
    """Signed distance from a point to the nearest obstacle or wall (negative inside), cm; boxes extended."""
    d = min(min(px, width - px), min(py, height - py))
    for i in range(n_circles):
        d = min(d, math.sqrt((px - circles[i, 0]) ** 2 + (py - circles[i, 1]) ** 2) - circles[i, 2])
    for i in range(n_boxes):
        d = min(
            d,
            box_signed_distance(px, py, boxes[i, 0], boxes[i, 1], boxes[i, 2], boxes[i, 3], boxes[i, 5], boxes[i, 6]),
        )
    return d


def cast_rays_numpy(origins, angles, circles, boxes, width, height) -> np.ndarray:
    """Plain NumPy reference of :func:`cast_rays`: (K, 2), (K,) -> (K,) cm."""
    o = np.asarray(origins, dtype=np.float64)
    d = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        # walls
        tx = np.where(d[:, 0] > 0, (width - o[:, 0]) / d[:, 0], np.where(d[:, 0] < 0, -o[:, 0] / d[:, 0], np.inf))
        ty = np.where(d[:, 1] > 0, (height - o[:, 1]) / d[:, 1], np.where(d[:, 1] < 0, -o[:, 1] / d[:, 1], np.inf))
        t = np.minimum(tx, ty)
        outside = (o[:, 0] <= 0) | (o[:, 1] <= 0) | (o[:, 0] >= width) | (o[:, 1] >= height)
        t = np.where(outside, 0.0, t)
        # circles
        if len(circles):
            f = o[:, None, :] - circles[None, :, :2]
            c = (f**2).sum(-1) - circles[None, :, 2] ** 2
            b = (f * d[:, None, :]).sum(-1)
            disc = b * b - c
            hit = np.where((b < 0) & (disc >= 0), -b - np.sqrt(np.maximum(disc, 0)), np.inf)
            hit = np.where(c <= 0, 0.0, hit)
            t = np.minimum(t, hit.min(-1))
        # boxes
        if len(boxes):
            cs, sn = np.cos(boxes[:, 4]), np.sin(boxes[:, 4])
            rel = o[:, None, :] - boxes[None, :, :2]
            p = np.stack([rel[..., 0] * cs + rel[..., 1] * sn, -rel[..., 0] * sn + rel[..., 1] * cs], -1)
            u = np.stack([d[:, None, 0] * cs + d[:, None, 1] * sn, -d[:, None, 0] * sn + d[:, None, 1] * cs], -1)
            h = boxes[None, :, 2:4]
            t1, t2 = (-h - p) / u, (h - p) / u
            lo, hi = np.minimum(t1, t2), np.maximum(t1, t2)
            parallel = u == 0
            lo = np.where(parallel, np.where(np.abs(p) <= h, -np.inf, np.inf), lo)
            hi = np.where(parallel, np.where(np.abs(p) <= h, np.inf, -np.inf), hi)
            near, far = lo.max(-1), hi.min(-1)
            hit = np.where((near <= far) & (far >= 0), np.maximum(near, 0.0), np.inf)
            inside = (np.abs(p) <= h).all(-1)
            t = np.minimum(t, np.where(inside, 0.0, hit).min(-1))
    return t
