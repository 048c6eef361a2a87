"""Robots on every core: a kernel that runs robots ``first <= b < last`` start to end, called on threads.

numba kernels that release the GIL (``nogil=True``) run on a thread pool, one
contiguous chunk of robots per call.  Each robot's episode runs start to end in
one call, so results do not depend on the thread count.  (numba's ``prange``
cannot take a policy's parameter tuple into its parallel region, and one
parallel region per time step measured far slower than whole episodes per thread.)
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import config


def run_parallel(kernel, n_robots: int, *args, threads: int | None = None, chunks_per_thread: int = 8) -> None:
    """``kernel(*args, first, last)`` over robots 0..n_robots-1 on ``threads`` threads (default numba's,
    ``NUMBA_NUM_THREADS``: every core).

    Robots go in contiguous chunks, ``chunks_per_thread`` per thread, handed out as threads come free:
    episodes that end at different times want small chunks to keep every core busy to the end; robots
    that all run the same number of steps want one chunk per thread.
    """
    n = max(1, min(n_robots, threads or config.NUMBA_NUM_THREADS))
    if n == 1:
        kernel(*args, 0, n_robots)
        return
    bounds = np.linspace(0, n_robots, min(n_robots, chunks_per_thread * n) + 1).astype(np.int64)
    with ThreadPoolExecutor(n) as pool:
        for done in [pool.submit(kernel, *args, int(lo), int(hi)) for lo, hi in zip(bounds[:-1], bounds[1:])]:
            done.result()
