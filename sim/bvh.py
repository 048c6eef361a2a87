"""A bounding-volume hierarchy over an arena's boxes, so sensing and clearance cost what the nearby boxes
cost, not what all of them cost.

Hand-written because the kernels walk it per sensor cone inside numba; the libraries that build BVHs
(trimesh, PyBullet) cannot be called from there.  An occupancy-grid map becomes hundreds to tens of
thousands of merged boxes (``sim.maps.grid_boxes``); listing every box nearest first, per robot and step,
made a 1000 x 1000-cell map sense at 2 % of the rate of its shapes.

Layout (one arena): the boxes are reordered so that each leaf holds a run of them, and the nodes are
stored in depth-first order, a node's first child right after it.  ``nodes`` (N, 5): the node's
axis-aligned bounding box as centre x, y and half extents ex, ey, then its half diagonal (cm).  ``links``
(N, 3) int64: ``skip`` (the node after its subtree), ``first`` box and ``count`` of boxes (0 for an inner
node).  A walk needs no stack: enter a node, or jump to its ``skip``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, types
from numba.extending import overload

from .cones import box_row_in_sector
from .raycast import box_signed_distance, clearance

LEAF_BOXES = 4  # boxes a leaf holds at most
#: arenas of at most this many boxes get no hierarchy: their boxes join the circles' nearest-first list
#: (``sim.cones.nearest_first``), which costs less for a handful (the T1-SFLS loop on dense arenas ran 25 %
#: slower through a hierarchy of their few boxes)
LISTED_BOXES = 32
NODE_FIELDS = 5  # cx, cy, ex, ey, rho
LINK_FIELDS = 3  # skip, first, count


class Hierarchies(NamedTuple):
    """The hierarchies of G arenas' boxes, padded: ``nodes`` (G, N, 5), ``links`` (G, N, 3) int64, ``n_nodes``
    (G,) (0: that arena's boxes are listed instead)."""

    nodes: np.ndarray
    links: np.ndarray
    n_nodes: np.ndarray


def box_extents(boxes: np.ndarray) -> np.ndarray:
    """Half extents (Nb, 2) of the axis-aligned bounds of extended boxes (Nb, 8) (``sim.raycast.extend_boxes``)."""
    cs, sn = np.abs(boxes[:, 5]), np.abs(boxes[:, 6])
    return np.column_stack([cs * boxes[:, 2] + sn * boxes[:, 3], sn * boxes[:, 2] + cs * boxes[:, 3]])


def build_bvh(boxes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The hierarchy of extended boxes (Nb, 8).

    Returns
    -------
    order : (Nb,) int64, the boxes' new order (leaves hold runs of ``boxes[order]``);
    nodes : (N, 5) float64 and links : (N, 3) int64, as the module describes; N = 0 (no hierarchy) for
    LISTED_BOXES boxes or fewer.
    """
    n = boxes.shape[0]
    if n <= LISTED_BOXES:
        return np.arange(n), np.zeros((0, NODE_FIELDS)), np.zeros((0, LINK_FIELDS), dtype=np.int64)
    extents = box_extents(boxes)
    low, high = boxes[:, :2] - extents, boxes[:, :2] + extents
    order = np.arange(n)
    nodes, links = [], []

    def build(first: int, last: int) -> None:  # boxes order[first:last]; splits at the median centre
        members = order[first:last]
        lo, hi = low[members].min(axis=0), high[members].max(axis=0)
        centre, half = (lo + hi) / 2, (hi - lo) / 2
        me = len(nodes)
        nodes.append([centre[0], centre[1], half[0], half[1], math.hypot(half[0], half[1])])
        links.append([0, first, last - first])
        if last - first > LEAF_BOXES:
            axis = int(half[1] > half[0])
            middle = (last - first) // 2
            split = np.argpartition(boxes[members, axis], middle)
            order[first:last] = members[split]
            links[me][2] = 0
            build(first, first + middle)
            build(first + middle, last)
        links[me][0] = len(nodes)

    build(0, n)
    return order, np.array(nodes, dtype=np.float64), np.array(links, dtype=np.int64)


@njit(cache=True, inline="always", error_model="numpy")
def _may_improve_box(ox, oy, u1x, u1y, u2x, u2y, cx, cy, ex, ey, best):
    """Whether the axis-aligned box centred at (cx, cy) with half extents ex, ey can meet the sector nearer than
    ``best``: not wholly outside either edge's half-plane (its farthest corner on the inner side), and nearer."""
    vx, vy = cx - ox, cy - oy
    if u1x * vy - u1y * vx + abs(u1x) * ey + abs(u1y) * ex < 0.0:
        return False
    if vx * u2y - vy * u2x + abs(u2y) * ex + abs(u2x) * ey < 0.0:
        return False
    dx = max(abs(vx) - ex, 0.0)
    dy = max(abs(vy) - ey, 0.0)
    return dx * dx + dy * dy < best * best


@njit(cache=True, inline="always", error_model="numpy")
def bvh_sector_nearest(ox, oy, u1x, u1y, u2x, u2y, limit, boxes, nodes, links, n_nodes):
    """Nearest box inside the sector from u1 counter-clockwise to u2 (``sim.cones.box_in_sector``), when nearer
    than ``limit``; ``limit`` otherwise.  Boxes in the hierarchy's order."""
    best = limit
    i = 0
    while i < n_nodes:
        skip, first, count = links[i, 0], links[i, 1], links[i, 2]
        if not _may_improve_box(ox, oy, u1x, u1y, u2x, u2y, nodes[i, 0], nodes[i, 1], nodes[i, 2], nodes[i, 3], best):
            i = skip
        elif count == 0:
            i += 1
        else:
            for k in range(first, first + count):
                cs, sn = abs(boxes[k, 5]), abs(boxes[k, 6])
                ex, ey = cs * boxes[k, 2] + sn * boxes[k, 3], sn * boxes[k, 2] + cs * boxes[k, 3]
                if _may_improve_box(ox, oy, u1x, u1y, u2x, u2y, boxes[k, 0], boxes[k, 1], ex, ey, best):
                    best = min(best, box_row_in_sector(ox, oy, u1x, u1y, u2x, u2y, boxes, k))
            i = skip
    return best


@njit(cache=True, inline="always", error_model="numpy")
def bvh_clearance(px, py, limit, boxes, nodes, links, n_nodes):
    """Signed distance from a point to the nearest box (negative inside), when below ``limit``; ``limit``
    otherwise.  Boxes in the hierarchy's order."""
    best = limit
    i = 0
    while i < n_nodes:
        skip, first, count = links[i, 0], links[i, 1], links[i, 2]
        if box_signed_distance(px, py, nodes[i, 0], nodes[i, 1], nodes[i, 2], nodes[i, 3], 1.0, 0.0) >= best:
            i = skip  # a box inside the node's bounds lies no nearer than they do, inside them too
        elif count == 0:
            i += 1
        else:
            for k in range(first, first + count):
                b = boxes[k]
                best = min(best, box_signed_distance(px, py, b[0], b[1], b[2], b[3], b[5], b[6]))
            i = skip
    return best


def arena_tree(tree, g):
    """Row g of ``tree`` (None or :class:`Hierarchies`): None, or its (nodes, links, n_nodes)."""


def listed_boxes(tree, n_boxes):
    """How many of an arena's ``n_boxes`` boxes a search lists one by one: all of them, unless they have a
    hierarchy (``tree``: :func:`arena_tree`)."""


def boxes_in_sector(tree, ox, oy, u1x, u1y, u2x, u2y, nearest, bound, boxes):
    """``nearest`` (a cone's reading from everything else), or the nearest of the arena's boxes inside the
    sector when their hierarchy (:func:`arena_tree`) finds one nearer than it and than ``bound``."""


def boxes_clearance(tree, px, py, d, boxes):
    """``d`` (a point's clearance from everything else), or its clearance from the arena's boxes when nearer."""


# Overloads, so that a world without hierarchies (tree None) compiles to the plain list search, with no
# code of the hierarchy in its loops: a branch on n_nodes left in them made the T1-SFLS loop 15 % slower.
@overload(arena_tree, inline="always")
def _arena_tree(tree, g):
    if isinstance(tree, types.NoneType):
        return lambda tree, g: None
    return lambda tree, g: (tree.nodes[g], tree.links[g], tree.n_nodes[g])


@overload(listed_boxes, inline="always")
def _listed_boxes(tree, n_boxes):
    if isinstance(tree, types.NoneType):
        return lambda tree, n_boxes: n_boxes
    return lambda tree, n_boxes: n_boxes if tree[2] == 0 else 0


@overload(boxes_in_sector, inline="always")
def _boxes_in_sector(tree, ox, oy, u1x, u1y, u2x, u2y, nearest, bound, boxes):
    if isinstance(tree, types.NoneType):
        return lambda tree, ox, oy, u1x, u1y, u2x, u2y, nearest, bound, boxes: nearest

    def search(tree, ox, oy, u1x, u1y, u2x, u2y, nearest, bound, boxes):
        nodes, links, n_nodes = tree
        limit = min(nearest, bound)
        found = bvh_sector_nearest(ox, oy, u1x, u1y, u2x, u2y, limit, boxes, nodes, links, n_nodes)
        return found if found < limit else nearest

    return search


@overload(boxes_clearance, inline="always")
def _boxes_clearance(tree, px, py, d, boxes):
    if isinstance(tree, types.NoneType):
        return lambda tree, px, py, d, boxes: d

    def search(tree, px, py, d, boxes):
        nodes, links, n_nodes = tree
        return d if n_nodes == 0 else bvh_clearance(px, py, d, boxes, nodes, links, n_nodes)

    return search


@njit(cache=True, inline="always", error_model="numpy")
def clearance_in(world, a, px, py):
    """``sim.raycast.clearance`` of a point in row ``a`` of a ``sim.raycast.ArenaArrays``, its boxes searched
    through their hierarchy when they have one."""
    return clearance_within(world, a, px, py, math.inf)


@njit(cache=True, inline="always", error_model="numpy")
def clearance_within(world, a, px, py, bound):
    """:func:`clearance_in`, when it is at most ``bound`` (cm).  A known bound prunes the hierarchy's search:
    a point h from one of clearance c has clearance at most c + h."""
    w = world
    g = w.box_row[a]
    tree = arena_tree(w.tree, g)
    listed = listed_boxes(tree, w.n_boxes[g])
    d = clearance(px, py, w.circles[a], w.n_circles[a], w.boxes[g], listed, w.sizes[a, 0], w.sizes[a, 1])
    return min(d, boxes_clearance(tree, px, py, min(d, bound), w.boxes[g]))
