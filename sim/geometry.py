"""Distances from points to the static map (plain NumPy; used for checks and metrics)."""

from __future__ import annotations

import numpy as np


def box_distance(px, py, boxes: np.ndarray) -> np.ndarray:
    """Signed distance from points to rotated boxes (negative inside: minus the depth).

    Parameters
    ----------
    px, py : (...,) cm.   boxes : (Nb, 5) x, y, half width, half height, angle (rad).

    Returns
    -------
    (..., Nb) cm
    """
    px = np.asarray(px, dtype=np.float64)[..., None]
    py = np.asarray(py, dtype=np.float64)[..., None]
    cx, cy, hw, hh, ang = (boxes[:, k] for k in range(5))
    dx, dy = px - cx, py - cy
    cos, sin = np.cos(ang), np.sin(ang)
    lx = np.abs(dx * cos + dy * sin) - hw  # box frame, folded into the first quadrant
    ly = np.abs(-dx * sin + dy * cos) - hh
    return np.hypot(np.maximum(lx, 0.0), np.maximum(ly, 0.0)) + np.minimum(np.maximum(lx, ly), 0.0)


def static_clearances(arena, px, py) -> dict[str, np.ndarray]:
    """Signed distance from points to each kind of static obstacle (negative inside).

    Returns a mapping ``{"walls": (...,), "circles": (..., Nc), "boxes": (..., Nb)}``.
    """
    px = np.asarray(px, dtype=np.float64)
    py = np.asarray(py, dtype=np.float64)
    walls = np.minimum(np.minimum(px, arena.width - px), np.minimum(py, arena.height - py))
    c = arena.circle_array()
    circles = np.hypot(px[..., None] - c[:, 0], py[..., None] - c[:, 1]) - c[:, 2]
    return {"walls": walls, "circles": circles, "boxes": box_distance(px, py, arena.box_array())}


def point_clearance(arena, x: float, y: float) -> tuple[float, str]:
    """Distance from (x, y) to the nearest static obstacle or wall, and which it is."""
    d = static_clearances(arena, x, y)
    best, which = float(d["walls"]), "the arena's walls"
    for kind, label in (("circles", "circle"), ("boxes", "box/wall")):
        if d[kind].size and d[kind].min() < best:
            i = int(np.argmin(d[kind]))
            best, which = float(d[kind][i]), f"obstacle {label} #{i}"
    return best, which
