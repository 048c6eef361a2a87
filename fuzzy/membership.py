"""Generalized bell membership function (the paper's Table 2 names: a, b, c)."""

from __future__ import annotations

import numpy as np


def gbell(x, a, b, c):
    """Generalized bell membership ``1 / (1 + |(x - c) / a| ** (2 b))``.

    The same function and the same floating-point order of operations as
    ``skfuzzy.gbellmf``, so both give identical values.

    Parameters
    ----------
    x : array_like
        Points of the universe (any shape; broadcasts with the parameters).
    a : array_like
        Half width (> 0), in the units of ``x``.
    b : array_like
        Slope control (> 0), dimensionless.
    c : array_like
        Centre, in the units of ``x``.

    Returns
    -------
    numpy.ndarray
        Membership grades in [0, 1], the broadcast shape of the arguments.
    """
    x, a, b, c = (np.asarray(v, dtype=np.float64) for v in (x, a, b, c))
    return 1.0 / (1.0 + np.abs((x - c) / a) ** (2 * b))
