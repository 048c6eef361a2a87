"""The T1-SFLS navigator (``fuzzy.Navigator``) in the compiled closed loop: its step reads the observation row by
``sim.observation``'s names and drives :func:`fuzzy.navigator.navigate` (registered as the navigator's
:func:`sim.closed_loop.compiled_form`, so ``sim.rollout`` runs any ``Navigator`` compiled)."""

from __future__ import annotations

from numba import njit

from fuzzy import Navigator
from fuzzy.navigator import navigate

from ..closed_loop import compiled_form
from ..observation import D_F, D_L, D_R, GOAL_BEARING

GRADES = 6  # memory: scratch for the six grades (the navigator keeps nothing between steps)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def navigator_step(params, b, obs, memory, out):
    """Robot b's wheel speeds ``out`` (2,) from its row ``obs``: d_f, d_l, d_r and the goal's bearing."""
    navigate(params, b, obs[D_F], obs[D_L], obs[D_R], obs[GOAL_BEARING], memory, out)


@compiled_form.register
def _navigator_compiled(policy: Navigator):
    """(step, params, memory size) in weighted-average mode; None in centroid mode (the loop steps it in Python)."""
    params = policy.kernel_params()
    return None if params is None else (navigator_step, params, GRADES)
