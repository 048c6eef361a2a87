import warnings

import numpy as np
import pytest

from fuzzy import LOWER, UPPER


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


def random_thetas(rng, n):
    """n parameter vectors drawn uniformly inside the paper's bounds, (n, 30)."""
    return LOWER + rng.random((n, 30)) * (UPPER - LOWER)


@pytest.fixture(autouse=True)
def _quiet_skfuzzy():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", module="skfuzzy")
        yield
