"""The indexed binary heap the grid searches share (the fusion navigator's map, ``sim.grid_planner``).

Cells are queued by (estimate ``f``, then ``distance``, then index), so ties break the same way on every
machine.  ``heap`` (n,) holds the queued cells, ``slot`` (cells,) each cell's place in it (-1 when not
queued).  Hand-written because numba has no decrease-key queue.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always")
def before(f, distance, a, b):
    """Whether cell ``a`` comes off the search's queue before cell ``b``: by (estimate, distance, index)."""
    if f[a] != f[b]:
        return f[a] < f[b]
    if distance[a] != distance[b]:
        return distance[a] < distance[b]
    return a < b


@njit(cache=True, inline="always")
def sift_up(heap, slot, f, distance, k):
    """Move the queue entry at ``k`` up to its place (its key has become smaller or it is new)."""
    c = heap[k]
    while k > 0:
        up = (k - 1) >> 1
        if not before(f, distance, c, heap[up]):
            break
        heap[k] = heap[up]
        slot[heap[k]] = k
        k = up
    heap[k], slot[c] = c, k


@njit(cache=True, inline="always")
def pop_first(heap, slot, f, distance, n):
    """Take the first cell off the queue of ``n`` cells; returns it (the queue then holds n - 1)."""
    first, last = heap[0], heap[n - 1]
    slot[first] = -1
    n -= 1
    k = 0
    while True:
        child = 2 * k + 1
        if child >= n:
            break
        if child + 1 < n and before(f, distance, heap[child + 1], heap[child]):
            child += 1
        if not before(f, distance, heap[child], last):
            break
        heap[k] = heap[child]
        slot[heap[k]] = k
        k = child
    if n > 0:
        heap[k], slot[last] = last, k
    return first
