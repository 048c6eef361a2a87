import os
import warnings

import numpy as np
import pytest
from hypothesis import settings

from fuzzy import LOWER, UPPER

# The suite draws the same hypothesis examples on every run, so a green run stays green;
# HYPOTHESIS_PROFILE=explore draws new ones each time to look for more failures.
settings.register_profile("repeatable", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "repeatable"))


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
