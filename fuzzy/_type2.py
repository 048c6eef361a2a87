"""Numba kernels of interval type-2 systems (:mod:`fuzzy.type2`): grade intervals, firing intervals and
centre-of-sets type reduction, one sample at a time, so that a compiled policy step calls the same code as
the batch.

Type reduction takes points y (the consequents' centres, or a rule's own command) each with an interval of
weights [lower, upper].  ``KARNIK_MENDEL`` returns the midpoint of the type-reduced interval [y_l, y_r]:
y_l is the least weighted average any weights in the intervals give, reached with upper weights on the
points left of a switch point and lower ones right of it (Karnik and Mendel 2001); y_r the greatest, the
other way round.  KM and EKM find the switch point by iterating; here every switch point is scanned over
running sums, which gives their fixed point in one pass with no stopping rule.  ``NIE_TAN`` weighs each point
by the middle of its interval (Nie and Tan 2008): one weighted average, no sort.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# membership shapes (fuzzy.type2.MEMBERSHIPS, in order): a bell or a Gaussian with an uncertain width or centre
BELL_WIDTH, BELL_CENTRE, GAUSS_WIDTH, GAUSS_CENTRE = 0, 1, 2, 3
KARNIK_MENDEL, NIE_TAN = 0, 1  # fuzzy.type2.TYPE_REDUCTIONS, in order


@njit(cache=True, inline="always", error_model="numpy")
def _bell(x, a, b, c):
    return 1.0 / (1.0 + abs((x - c) / a) ** (2.0 * b))


@njit(cache=True, inline="always", error_model="numpy")
def _gauss(x, sigma, c):
    z = (x - c) / sigma
    return math.exp(-0.5 * z * z)


@njit(cache=True, inline="always", error_model="numpy")
def grade_interval(x, p, membership):
    """(lower, upper) grade of x in a term with parameters p (4,): a bell's (a, b, c, fou) or a Gaussian's
    (sigma, c, fou, unused).  The footprint fou in [0, 1) scales the width by 1 -/+ fou (``*_WIDTH``) or
    spreads the centre over c -/+ fou times the width (``*_CENTRE``)."""
    if membership == BELL_WIDTH:
        return _bell(x, p[0] * (1.0 - p[3]), p[1], p[2]), _bell(x, p[0] * (1.0 + p[3]), p[1], p[2])
    if membership == GAUSS_WIDTH:
        return _gauss(x, p[0] * (1.0 - p[2]), p[1]), _gauss(x, p[0] * (1.0 + p[2]), p[1])
    if membership == BELL_CENTRE:
        left, right = p[2] - p[3] * p[0], p[2] + p[3] * p[0]
        g_left, g_right = _bell(x, p[0], p[1], left), _bell(x, p[0], p[1], right)
    else:
        left, right = p[1] - p[2] * p[0], p[1] + p[2] * p[0]
        g_left, g_right = _gauss(x, p[0], left), _gauss(x, p[0], right)
    upper = g_left if x < left else (g_right if x > right else 1.0)
    return min(g_left, g_right), upper


@njit(cache=True, inline="always", error_model="numpy")
def firing_intervals(x, lo, hi, in_p, n_terms, membership, ante, product, grades, w_lower, w_upper):
    """Each rule's firing interval [w_lower, w_upper] (R,) for one sample x (I,), clipped to lo..hi (I,):
    in_p (I, T, 4) term parameters, n_terms (I,), ante (R, I) term per input (-1: any), grades (I, T, 2)
    scratch.  The AND (min or product) runs over the lower and the upper grades apart."""
    for v in range(x.shape[0]):
        xv = min(max(x[v], lo[v]), hi[v])
        for t in range(n_terms[v]):
            grades[v, t, 0], grades[v, t, 1] = grade_interval(xv, in_p[v, t], membership)
    for r in range(ante.shape[0]):
        s_lo, s_hi, named = 1.0, 1.0, False
        for v in range(ante.shape[1]):
            t = ante[r, v]
            if t < 0:
                continue
            g_lo, g_hi = grades[v, t, 0], grades[v, t, 1]
            if not named:
                s_lo, s_hi, named = g_lo, g_hi, True
            elif product:
                s_lo, s_hi = s_lo * g_lo, s_hi * g_hi
            else:
                s_lo, s_hi = min(s_lo, g_lo), min(s_hi, g_hi)
        w_lower[r], w_upper[r] = s_lo, s_hi


@njit(cache=True, inline="always", error_model="numpy")
def _sort_points(y, lower, upper, n):
    """Sort the first n points ascending, their weights with them (insertion sort: a handful of points)."""
    for i in range(1, n):
        yi, li, ui = y[i], lower[i], upper[i]
        j = i
        while j > 0 and y[j - 1] > yi:
            y[j], lower[j], upper[j] = y[j - 1], lower[j - 1], upper[j - 1]
            j -= 1
        y[j], lower[j], upper[j] = yi, li, ui


@njit(cache=True, inline="always", error_model="numpy")
def karnik_mendel(y, lower, upper, n):
    """The type-reduced interval (y_l, y_r) of the first n points y with weight intervals [lower, upper];
    sorts them in place.  NaN when no upper weight is positive."""
    _sort_points(y, lower, upper, n)
    num, den = 0.0, 0.0
    for i in range(n):
        num += y[i] * lower[i]
        den += lower[i]
    num_r, den_r = num, den
    y_l = num / den if den > 0.0 else math.inf
    for i in range(n):  # points 0..i at their upper weights
        num += y[i] * (upper[i] - lower[i])
        den += upper[i] - lower[i]
        if den > 0.0:
            y_l = min(y_l, num / den)
    y_r = num_r / den_r if den_r > 0.0 else -math.inf
    for i in range(n - 1, -1, -1):  # points i..n-1 at their upper weights
        num_r += y[i] * (upper[i] - lower[i])
        den_r += upper[i] - lower[i]
        if den_r > 0.0:
            y_r = max(y_r, num_r / den_r)
    if not den > 0.0:
        return math.nan, math.nan
    return y_l, y_r


@njit(cache=True, inline="always", error_model="numpy")
def type_reduce(y, lower, upper, n, reduction, mid):
    """The crisp output of the first n points y with weight intervals [lower, upper] (sorted in place for
    ``KARNIK_MENDEL``): the type-reduced interval's midpoint, or the Nie-Tan average; ``mid`` when no rule
    fires."""
    if reduction == NIE_TAN:
        num, den = 0.0, 0.0
        for i in range(n):
            num += y[i] * (lower[i] + upper[i])
            den += lower[i] + upper[i]
        return num / den if den > 0.0 else mid
    y_l, y_r = karnik_mendel(y, lower, upper, n)
    return mid if math.isnan(y_l) else 0.5 * (y_l + y_r)


@njit(cache=True, inline="always", error_model="numpy")
def infer_sample(x, lo, hi, in_p, n_terms, membership, ante, product, cons, centres, mid, reduction, scratch, out):
    """Centre-of-sets inference of one sample x (I,): rules naming the same output term pool their weight
    intervals (exact: equal points take equal weights at both ends).  centres (O, U) the output terms'
    centres (Sugeno: U = R, the rules' constants); scratch (:func:`scratch_size`,); out (O,) written."""
    n_in, n_t = in_p.shape[0], in_p.shape[1]
    R, U = ante.shape[0], centres.shape[1]
    grades = scratch[: 2 * n_in * n_t].reshape((n_in, n_t, 2))
    at = 2 * n_in * n_t
    w_lo, w_hi = scratch[at : at + R], scratch[at + R : at + 2 * R]
    at += 2 * R
    y, p_lo, p_hi = scratch[at : at + U], scratch[at + U : at + 2 * U], scratch[at + 2 * U : at + 3 * U]
    firing_intervals(x, lo, hi, in_p, n_terms, membership, ante, product, grades, w_lo, w_hi)
    for o in range(cons.shape[1]):
        for u in range(U):
            y[u], p_lo[u], p_hi[u] = centres[o, u], 0.0, 0.0
        for r in range(R):
            p_lo[cons[r, o]] += w_lo[r]
            p_hi[cons[r, o]] += w_hi[r]
        out[o] = type_reduce(y, p_lo, p_hi, U, reduction, mid[o])


@njit(cache=True, inline="always")
def scratch_size(n_in, n_terms, n_rules, n_points):
    """Scratch values :func:`infer_sample` needs: grades, firing intervals and the points with their weights."""
    return 2 * n_in * n_terms + 2 * n_rules + 3 * n_points


@njit(cache=True, error_model="numpy")
def infer_batch(x, lo, hi, in_p, n_terms, membership, ante, product, cons, centres, mid, reduction, out):
    """M systems on their inputs: x (Q, N, I), Q in {1, M}; in_p (P, I, T, 4) and centres (P, O, U), P in
    {1, M}; out (M, N, O)."""
    M, N = out.shape[0], out.shape[1]
    scratch = np.empty(scratch_size(in_p.shape[1], in_p.shape[2], ante.shape[0], centres.shape[2]))
    for m in range(M):
        p = m if in_p.shape[0] > 1 else 0
        q = m if x.shape[0] > 1 else 0
        for n in range(N):
            infer_sample(
                x[q, n], lo, hi, in_p[p], n_terms, membership, ante, product, cons, centres[p], mid, reduction,
                scratch, out[m, n],
            )  # fmt: skip
