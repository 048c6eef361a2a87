"""Wind Driven Optimization (Bayraktar et al. 2013), as the reference algorithm defines it, vectorized."""

from . import benchmarks
from .minimize import IterationState, OptimizeResult, minimize
from .optimizer import WDOSettings, WindDrivenOptimizer, load_state, save_state

__all__ = [
    "IterationState",
    "OptimizeResult",
    "minimize",
    "WDOSettings",
    "WindDrivenOptimizer",
    "load_state",
    "save_state",
    "benchmarks",
]
