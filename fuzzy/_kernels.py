"""Numba-compiled inference: the fast path of :mod:`fuzzy.engine`.

Written by hand because no fuzzy library evaluates a population of
controllers over a batch of inputs at this speed (skfuzzy.control manages a
few hundred evaluations a second).  The plain NumPy path in
:mod:`fuzzy.engine` is the readable reference; tests hold this file to it.

Memberships and rule strengths are computed a column of inputs at a time so
that LLVM vectorizes them (with the polynomial exp/log of
:mod:`fuzzy._vecmath`).

Centroid without touching every universe point: the aggregated set
``max(min(w_lo, L), min(w_hi, H))`` of two sampled unimodal terms L and H is,
between a handful of breakpoints, one of four pieces (the constant w_lo or
w_hi, or the curve L or H).  The breakpoints are where L or H crosses w_lo or
w_hi (from each bell's inverse, settled on the samples) and where L and H cross each other
(fixed per candidate, found at compile time).  Each piece's trapezoid area and
moment come from prefix sums, kept as double-double so that differences stay
accurate.  The segments holding a point where a term crosses its own cut are
then integrated exactly with that point inserted, which is what
``skfuzzy.control`` does.  Cost: O(log K) per output instead of O(K).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._vecmath import pow_pos


@njit(cache=True, error_model="numpy")
def two_sum_prefix(values):
    """Prefix sums of (..., K) values as (hi, lo) double-double, each (..., K + 1)."""
    flat = values.reshape(-1, values.shape[-1])
    hi = np.zeros((flat.shape[0], flat.shape[1] + 1))
    lo = np.zeros_like(hi)
    for i in range(flat.shape[0]):
        s = 0.0
        c = 0.0
        for k in range(flat.shape[1]):
            v = flat[i, k]
            t = s + v  # Knuth's TwoSum
            bp = t - s
            err = (s - (t - bp)) + (v - bp)
            s = t
            c += err
            hi[i, k + 1] = s
            lo[i, k + 1] = c
    shape = values.shape[:-1] + (values.shape[-1] + 1,)
    return hi.reshape(shape), lo.reshape(shape)


@njit(cache=True, inline="always", error_model="numpy")
def _range_sum(hi, lo, piece, kind, s, e):
    return (hi[piece, kind, e] - hi[piece, kind, s]) + (lo[piece, kind, e] - lo[piece, kind, s])


@njit(cache=True, inline="always", error_model="numpy")
def _flip_segments(mf, peak, cut, d, shape, out, n_out):
    """Append segments k where (mf[k] >= cut) != (mf[k + 1] >= cut), for unimodal mf.

    ``d`` is the bell's own inverse at ``cut``, ``a (1 / cut - 1) ** (1 / (2 b))``
    (see :func:`_cut_distances`); ``shape`` = (a, 1 / (2 b), c, universe start,
    1 / spacing).  ``c -+ d`` gives each segment to within rounding, and a
    step or two along the samples settles it, so the answer depends only on
    the samples (as skfuzzy's does).
    """
    last = mf.shape[0] - 1
    if mf[peak] < cut:
        return n_out
    c, y0, inv_h = shape[2], shape[3], shape[4]
    if mf[0] < cut:  # rising side, False ... True: the last False
        k = int(min(max((c - d - y0) * inv_h, 0.0), float(peak - 1)))
        while mf[k + 1] < cut:
            k += 1
        while mf[k] >= cut:
            k -= 1
        out[n_out] = k
        n_out += 1
    if mf[last] < cut:  # falling side, True ... False: the last True
        k = int(min(max((c + d - y0) * inv_h, float(peak)), float(last - 1)))
        while mf[k + 1] >= cut:
            k += 1
        while mf[k] < cut:
            k -= 1
        out[n_out] = k
        n_out += 1
    return n_out


@njit(cache=True, inline="always", error_model="numpy")
def _cut_distances(lo_shape, hi_shape, w_lo, w_hi, dist):
    """dist[j, n]: half width at which L, H, L, H reach w_lo, w_hi, w_hi, w_lo.

    The bell's inverse ``a (1 / w - 1) ** (1 / (2 b))`` over a column of cuts
    (N,) at a time, so the pows vectorize.
    """
    for j in range(4):
        shape = lo_shape if j % 2 == 0 else hi_shape
        cuts = w_lo if j == 0 or j == 3 else w_hi
        a = shape[0]
        inv_2b = shape[1]
        row = dist[j]
        for n in range(cuts.shape[0]):
            cut = cuts[n]
            ratio = 1.0 / cut - 1.0 if cut < 1.0 else 0.0
            row[n] = a * pow_pos(ratio, inv_2b)


@njit(cache=True, inline="always", error_model="numpy")
def _agg_at(y, k, universe, lo_mf, hi_mf, w_lo, w_hi):
    """Aggregated set at y inside segment k, the terms linearly interpolated."""
    t = (y - universe[k]) / (universe[k + 1] - universe[k])
    lo = min(lo_mf[k] + t * (lo_mf[k + 1] - lo_mf[k]), w_lo)
    hi = min(hi_mf[k] + t * (hi_mf[k + 1] - hi_mf[k]), w_hi)
    return max(lo, hi)


@njit(cache=True, inline="always", error_model="numpy")
def _trapezoid(x1, x2, y1, y2):
    """Area and first moment of the straight segment (x1, y1)-(x2, y2)."""
    h = x2 - x1
    return 0.5 * h * (y1 + y2), h / 6.0 * (y1 * (2.0 * x1 + x2) + y2 * (x1 + 2.0 * x2))


@njit(cache=True, inline="always", error_model="numpy")
def _grid_area_moment(lo_mf, hi_mf, w_lo, w_hi, flips, n_flips, cross, n_cross, csum_hi, csum_lo, bounds):
    """Trapezoid area and moment of the aggregated set through the grid points.

    ``flips[:n_flips]`` are the segments where L or H crosses w_lo or w_hi.
    """
    K = lo_mf.shape[0]
    n = n_flips
    for i in range(n):
        bounds[i] = flips[i] + 1  # segment k ends a piece at boundary k + 1
 # segment k ends the piece at boundary k + 1
    for i in range(n_cross):
        bounds[n] = cross[i]
        n += 1
    bounds[n] = 0
    bounds[n + 1] = K
    n += 2
    for i in range(1, n):  # insertion sort: n is a dozen at most
        v = bounds[i]
        j = i - 1
        while j >= 0 and bounds[j] > v:
            bounds[j + 1] = bounds[j]
            j -= 1
        bounds[j + 1] = v
    area = 0.0
    moment = 0.0
    for i in range(1, n):
        s, e = bounds[i - 1], bounds[i]
        if e <= s:
            continue
        # Decide the piece by the same predicates (>=) whose flips bound the
        # interval, so that it holds on the whole interval, ties included.
        lo_clipped = lo_mf[s] >= w_lo
        hi_clipped = hi_mf[s] >= w_hi
        if lo_clipped and hi_clipped:
            take_lo = w_lo >= w_hi
        elif lo_clipped:
            take_lo = not hi_mf[s] >= w_lo
        elif hi_clipped:
            take_lo = lo_mf[s] >= w_hi
        else:
            take_lo = lo_mf[s] >= hi_mf[s]
        if take_lo:
            level, curve = (w_lo, -1) if lo_clipped else (0.0, 0)
        else:
            level, curve = (w_hi, -1) if hi_clipped else (0.0, 1)
        if curve < 0:
            area += level * _range_sum(csum_hi, csum_lo, 0, 0, s, e)
            moment += level * _range_sum(csum_hi, csum_lo, 0, 1, s, e)
        else:
            area += _range_sum(csum_hi, csum_lo, 1 + curve, 0, s, e)
            moment += _range_sum(csum_hi, csum_lo, 1 + curve, 1, s, e)
    return area, moment


@njit(cache=True, inline="always", error_model="numpy")
def _centroid_sums(
    lo_mf, hi_mf, lo_peak, hi_peak, lo_shape, hi_shape, w_lo, w_hi, universe, cross, n_cross, csum_hi, csum_lo,
    dist, flips, bounds,
):
    """Area and moment of the aggregated set with the cut crossings inserted.

    ``dist`` (4,): the cut distances of :func:`_cut_distances` for this input.
    """
    n_lo = _flip_segments(lo_mf, lo_peak, w_lo, dist[0], lo_shape, flips, 0)  # each term against its own cut
    n = _flip_segments(hi_mf, hi_peak, w_hi, dist[1], hi_shape, flips, n_lo)
    n_own = n
    n = _flip_segments(lo_mf, lo_peak, w_hi, dist[2], lo_shape, flips, n)  # ... and against the other's
    n = _flip_segments(hi_mf, hi_peak, w_lo, dist[3], hi_shape, flips, n)
    area, moment = _grid_area_moment(lo_mf, hi_mf, w_lo, w_hi, flips, n, cross, n_cross, csum_hi, csum_lo, bounds)
    n = n_own
    for i in range(n):
        k = flips[i]
        seen = False
        for j in range(i):  # a segment holding crossings of both terms is corrected once
            seen = seen or flips[j] == k
        if seen:
            continue
        y0 = universe[k]
        y1 = universe[k + 1]
        s_lo = y0
        s_hi = y0
        for j in range(n):
            if flips[j] == k:
                if j < n_lo:
                    s_lo = y0 + (w_lo - lo_mf[k]) * (y1 - y0) / (lo_mf[k + 1] - lo_mf[k])
                else:
                    s_hi = y0 + (w_hi - hi_mf[k]) * (y1 - y0) / (hi_mf[k + 1] - hi_mf[k])
        s1 = min(s_lo, s_hi)
        s2 = max(s_lo, s_hi)
        a0 = max(min(lo_mf[k], w_lo), min(hi_mf[k], w_hi))
        a3 = max(min(lo_mf[k + 1], w_lo), min(hi_mf[k + 1], w_hi))
        a1 = _agg_at(s1, k, universe, lo_mf, hi_mf, w_lo, w_hi)
        a2 = _agg_at(s2, k, universe, lo_mf, hi_mf, w_lo, w_hi)
        lin_area, lin_moment = _trapezoid(y0, y1, a0, a3)
        ar1, mo1 = _trapezoid(y0, s1, a0, a1)
        ar2, mo2 = _trapezoid(s1, s2, a1, a2)
        ar3, mo3 = _trapezoid(s2, y1, a2, a3)
        area += (ar1 + ar2 + ar3) - lin_area
        moment += (mo1 + mo2 + mo3) - lin_moment
    return area, moment


@njit(cache=True, inline="always", error_model="numpy")
def _memberships(x, q, in_params, p, fast_pow, mu):
    """mu[v, t, n] for one candidate's inputs x[q] (3, N)."""
    N = x.shape[2]
    for v in range(3):
        for t in range(2):
            a = in_params[p, v, t, 0]
            b = in_params[p, v, t, 1]
            c = in_params[p, v, t, 2]
            row = mu[v, t]
            col = x[q, v]
            if fast_pow:
                for n in range(N):
                    z = (col[n] - c) / a
                    row[n] = 1.0 / (1.0 + pow_pos(z * z, b))
            else:
                for n in range(N):
                    row[n] = 1.0 / (1.0 + abs((col[n] - c) / a) ** (2.0 * b))


@njit(cache=True, inline="always", error_model="numpy")
def _strengths(mu, antecedents, product, w):
    """w[r, n], the AND (min or product) of each rule's three antecedent grades."""
    N = mu.shape[2]
    for r in range(antecedents.shape[0]):
        m0 = mu[0, antecedents[r, 0]]
        m1 = mu[1, antecedents[r, 1]]
        m2 = mu[2, antecedents[r, 2]]
        row = w[r]
        if product:
            for n in range(N):
                row[n] = m0[n] * m1[n] * m2[n]
        else:
            for n in range(N):
                s = m0[n] if m0[n] < m1[n] else m1[n]
                row[n] = s if s < m2[n] else m2[n]


@njit(cache=True, error_model="numpy")
def infer(
    x, in_params, fast_pow, antecedents, consequents, centres, product, centroid,
    out_mf, out_peak, out_shape, cross, n_cross, csum_hi, csum_lo, universe, goal_rule, goal_cmd, mid, out,
):
    """Evaluate M controllers on their inputs.

    Parameters
    ----------
    x : (Q, 3, N) float64, clipped inputs by column; Q is 1 or M.
    in_params : (P, 3, 2, 3) a, b, c per input and term; P is 1 or M.
    fast_pow : bool, every input b >= 0.5 (use the vectorized pow).
    antecedents, consequents : (R, 3), (R, 2) int64 term indices.
    centres : (P, 2, 2) output term centres.
    product, centroid : bool, AND operator and defuzzification.
    out_mf : (P, 2, 2, K) sampled output terms (centroid only).
    out_peak : (P, 2, 2) index of each sampled term's maximum.
    out_shape : (P, 2, 2, 5) per sampled term: a, 1 / (2 b), c, universe[0], 1 / spacing.
    cross, n_cross : (P, 2, C), (P, 2) boundaries where (L >= H) flips.
    csum_hi, csum_lo : (P, 2, 3, 2, K + 1) double-double prefix sums of
        [weights, weights * L, weights * H] x [area, moment].
    universe : (K,) output universe.
    goal_rule : int, rule whose consequent is replaced by ``goal_cmd`` (-1: none).
    goal_cmd : (G, N, 2) crisp consequent of ``goal_rule``; G is 1 or M.
    mid : float, output when no rule fires.
    out : (M, N, 2) result, written in place.
    """
    M, N = out.shape[0], out.shape[1]
    R = antecedents.shape[0]
    mu = np.empty((3, 2, N))
    w = np.empty((R, N))
    w_lo = np.empty(N)
    w_hi = np.empty(N)
    dist = np.empty((4, N))
    dist_n = np.empty(4)
    flips = np.empty(8, dtype=np.int64)
    bounds = np.empty(10 + cross.shape[2], dtype=np.int64)
    for m in range(M):
        p = m if in_params.shape[0] > 1 else 0
        q = m if x.shape[0] > 1 else 0
        g = m if goal_cmd.shape[0] > 1 else 0
        if m == 0 or in_params.shape[0] > 1 or x.shape[0] > 1:
            _memberships(x, q, in_params, p, fast_pow, mu)
            _strengths(mu, antecedents, product, w)
        for o in range(2):
            if not centroid:
                c_lo = centres[p, o, 0]
                c_hi = centres[p, o, 1]
                for n in range(N):
                    num = 0.0
                    den = 0.0
                    for r in range(R):
                        if r == goal_rule:
                            c = goal_cmd[g, n, o]
                        else:
                            c = c_hi if consequents[r, o] else c_lo
                        num += w[r, n] * c
                        den += w[r, n]
                    out[m, n, o] = num / den if den > 0.0 else mid
                continue
            lo_mf = out_mf[p, o, 0]
            hi_mf = out_mf[p, o, 1]
            lo_shape = out_shape[p, o, 0]
            hi_shape = out_shape[p, o, 1]
            cross_po = cross[p, o]
            csum_hi_po = csum_hi[p, o]
            csum_lo_po = csum_lo[p, o]
            for n in range(N):
                lo_cut = 0.0
                hi_cut = 0.0
                for r in range(R):
                    if r != goal_rule:
                        if consequents[r, o]:
                            hi_cut = max(hi_cut, w[r, n])
                        else:
                            lo_cut = max(lo_cut, w[r, n])
                w_lo[n] = lo_cut
                w_hi[n] = hi_cut
            _cut_distances(lo_shape, hi_shape, w_lo, w_hi, dist)
            for n in range(N):
                for j in range(4):
                    dist_n[j] = dist[j, n]
                area, moment = _centroid_sums(
                    lo_mf, hi_mf, out_peak[p, o, 0], out_peak[p, o, 1], lo_shape, hi_shape, w_lo[n], w_hi[n],
                    universe, cross_po, n_cross[p, o], csum_hi_po, csum_lo_po, dist_n, flips, bounds,
                )
                y_obs = moment / area if area > 0.0 else mid
                if goal_rule < 0:
                    out[m, n, o] = y_obs
                    continue
                w_goal = w[goal_rule, n]
                w_obs = max(w_lo[n], w_hi[n]) if area > 0.0 else 0.0
                den = w_goal + w_obs
                out[m, n, o] = (w_goal * goal_cmd[g, n, o] + w_obs * y_obs) / den if den > 0.0 else mid


@njit(cache=True, error_model="numpy")
def infer_one(d_f, d_l, d_r, theta, antecedents, consequents, product, mid):
    """Weighted-average wheel speeds (m_r, m_l) of one controller for one clipped input.

    A lean entry point for latency: few arguments to unbox.  ``theta`` (30,).
    """
    mu = np.empty((3, 2))
    for v in range(3):
        xv = d_f if v == 0 else (d_l if v == 1 else d_r)
        for t in range(2):
            i = 6 * v + 3 * t
            mu[v, t] = 1.0 / (1.0 + abs((xv - theta[i + 2]) / theta[i]) ** (2.0 * theta[i + 1]))
    num_r = 0.0
    num_l = 0.0
    den = 0.0
    for r in range(antecedents.shape[0]):
        s = mu[0, antecedents[r, 0]]
        for v in range(1, 3):
            e = mu[v, antecedents[r, v]]
            s = s * e if product else min(s, e)
        num_r += s * theta[18 + 3 * consequents[r, 0] + 2]
        num_l += s * theta[24 + 3 * consequents[r, 1] + 2]
        den += s
    if den > 0.0:
        return num_r / den, num_l / den
    return mid, mid
