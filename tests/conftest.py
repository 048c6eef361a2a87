import os
import tempfile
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

# The oracle's check of the held-out arenas is cached on disk (sim.held_out): the tests' cache is their own,
# one per test session (its xdist workers share it).
_SESSION = os.environ.get("PYTEST_XDIST_TESTRUNUID", str(os.getpid()))
os.environ.setdefault("FWDO_CACHE_DIR", os.path.join(tempfile.gettempdir(), f"fwdo-test-cache-{_SESSION}"))


def pytest_configure(config):
    """Once, before xdist's workers start: a working tree's stale numba caches go (numba keeps a cached
    kernel's callees from other files as they were: ``pipeline.tuning.drop_stale_kernel_caches``)."""
    if "PYTEST_XDIST_WORKER" not in os.environ:
        from pipeline.tuning import drop_stale_kernel_caches

        if dropped := drop_stale_kernel_caches():
            print(f"removed {dropped} numba cache files older than the source: the kernels compile again")


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


def random_thetas(rng, n):
    """n parameter vectors drawn uniformly inside the paper's bounds, (n, 30)."""
    return LOWER + rng.random((n, 30)) * (UPPER - LOWER)


class Stepped:
    """A policy without its compiled form (its wheel range and reset kept): ``rollout`` and ``run_episode``
    step it from Python.  A subclass sees each step's observation and commands in :meth:`seen`."""

    def __init__(self, policy):
        self.policy = policy
        if hasattr(policy, "wheel_limits_cm_s"):
            self.wheel_limits_cm_s = policy.wheel_limits_cm_s

    def reset(self, n_robots):
        if hasattr(self.policy, "reset"):
            self.policy.reset(n_robots)

    def __call__(self, obs):
        out = self.policy(obs)
        self.seen(obs, out)
        return out

    def seen(self, obs, out):
        """After each step: nothing here."""


class Recorded(Stepped):
    """A navigator's NumPy form stepped from Python, recording each step's memory row (robot 0's)."""

    def __init__(self, policy):
        super().__init__(policy)
        self.rows = []

    def seen(self, obs, out):
        self.rows.append(self.policy.memory[0].copy())


@pytest.fixture(autouse=True)
def _quiet_skfuzzy():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", module="skfuzzy")
        yield
