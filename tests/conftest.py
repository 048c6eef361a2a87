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


class Recorded:
    """A navigator's NumPy form stepped from Python, recording each step's memory row (robot 0's)."""

    def __init__(self, policy):
        self.policy, self.wheel_limits_cm_s, self.rows = policy, policy.wheel_limits_cm_s, []

    def reset(self, n_robots):
        self.policy.reset(n_robots)

    def __call__(self, obs):
        out = self.policy(obs)
        self.rows.append(self.policy.memory[0].copy())
        return out


@pytest.fixture(autouse=True)
def _quiet_skfuzzy():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", module="skfuzzy")
        yield
