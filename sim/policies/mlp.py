"""A small multilayer perceptron on the lab's observations: the learned baseline, with no memory and no map.

Features (F = 5 + S): the three inputs / 150 cm, the goal's bearing / pi, tanh(goal distance / 100 cm) and
every sensor's range / its maximum.  One hidden layer of H tanh units, then two tanh outputs scaled to the
wheels' -v_max..v_max (cm/s, turning in place allowed).  Its parameters (D = H F + H + 2 H + 2) are laid
out once by :func:`mlp_layout`; a population of it is one parameter row per robot, as the tuners drive it.
The step is compiled (``sim.closed_loop``): a tuning's rollouts run it with no Python per step.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..observation import D_F, GOAL_BEARING, GOAL_DISTANCE, RANGES
from ..robot import KHEPERA3
from ..sensors import D_MAX_CM
from .ranging import CompiledStepPolicy
from .theta_files import named_from_yaml, named_to_yaml

HIDDEN = 8
DISTANCE_SCALE_CM = 100.0
INPUT_NAMES = ("d_f", "d_l", "d_r", "goal_bearing", "goal_distance") + tuple(s.name for s in KHEPERA3.sensors)


class Layout(NamedTuple):
    """Where each weight block lies in the parameter vector (D,)."""

    names: tuple[str, ...]
    hidden_weights: slice  # (H, F) row-major
    hidden_bias: slice  # (H,)
    output_weights: slice  # (2, H): right wheel, left wheel
    output_bias: slice  # (2,)


def mlp_layout(hidden: int = HIDDEN) -> Layout:
    """The parameter vector's blocks and names (``h3.d_f``: hidden unit 3's weight on d_f)."""
    F = len(INPUT_NAMES)
    names = [f"h{h}.{name}" for h in range(hidden) for name in INPUT_NAMES]
    names += [f"h{h}.bias" for h in range(hidden)]
    names += [f"{wheel}.h{h}" for wheel in ("v_r", "v_l") for h in range(hidden)] + ["v_r.bias", "v_l.bias"]
    at = np.cumsum([0, hidden * F, hidden, 2 * hidden, 2])
    return Layout(tuple(names), *(slice(int(a), int(b)) for a, b in zip(at[:-1], at[1:])))


def mlp_start(hidden: int = HIDDEN) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(start, lower, upper) of the search, each (D,): the start steers at the goal and sees nothing (unit 0
    reads the bearing, the wheels differ by it, both drive forward), every weight within +-4."""
    layout = mlp_layout(hidden)
    start = np.zeros(len(layout.names))
    start[layout.hidden_weights.start + INPUT_NAMES.index("goal_bearing")] = 3.0  # unit 0 (row 0)
    out = layout.output_weights.start
    start[out], start[out + hidden] = 1.0, -1.0  # v_r gains, v_l loses with a goal to the left
    start[layout.output_bias] = 0.5
    return start, np.full_like(start, -4.0), np.full_like(start, 4.0)


class MLPParams(NamedTuple):
    """``weights`` (R, D): one row for every robot, or one for all; ``max_range`` (S,) cm; ``v_max`` cm/s; where
    the hidden biases, output weights and output biases start in a row (:func:`mlp_layout`)."""

    weights: np.ndarray
    hidden: int
    max_range: np.ndarray
    v_max: float
    hidden_bias_at: int
    output_weights_at: int
    output_bias_at: int


@njit(cache=True, error_model="numpy")
def mlp_step(params, b, obs, memory, out):
    """Compiled form (``sim.closed_loop``): robot b's wheel speeds from its observation row."""
    w = params.weights[b if params.weights.shape[0] > 1 else 0]
    H, S = params.hidden, params.max_range.shape[0]
    F = 5 + S
    x = np.empty(F)
    for j in range(3):
        x[j] = obs[D_F + j] / D_MAX_CM
    x[3] = obs[GOAL_BEARING] / math.pi
    x[4] = math.tanh(obs[GOAL_DISTANCE] / DISTANCE_SCALE_CM)
    for s in range(S):
        x[5 + s] = obs[RANGES + s] / params.max_range[s]
    hidden = np.empty(H)
    for h in range(H):
        z = w[params.hidden_bias_at + h]
        for f in range(F):
            z += w[h * F + f] * x[f]  # the hidden weights start the row
        hidden[h] = math.tanh(z)
    for wheel in range(2):
        z = w[params.output_bias_at + wheel]
        for h in range(H):
            z += w[params.output_weights_at + wheel * H + h] * hidden[h]
        out[wheel] = params.v_max * math.tanh(z)


class MLPPolicy(CompiledStepPolicy):
    """The perceptron with parameters ``theta`` (D,), or (B, D) one row per robot (default :func:`mlp_start`)."""

    def __init__(self, theta=None, *, hidden: int = HIDDEN, v_max_cm_s: float = KHEPERA3.v_max_cm_s):
        layout = mlp_layout(hidden)
        weights = np.atleast_2d(np.asarray(mlp_start(hidden)[0] if theta is None else theta, dtype=np.float64))
        if weights.shape[1] != len(layout.names) or not np.isfinite(weights).all():
            raise ValueError(f"an MLP of {hidden} hidden units has {len(layout.names)} finite parameters per row")
        max_range = np.array([s.max_range_cm for s in KHEPERA3.sensors])
        self.step, self.memory_size = mlp_step, 1
        blocks = (layout.hidden_bias.start, layout.output_weights.start, layout.output_bias.start)
        self.params = MLPParams(np.ascontiguousarray(weights), int(hidden), max_range, float(v_max_cm_s), *blocks)
        self.wheel_limits_cm_s = (-float(v_max_cm_s), float(v_max_cm_s))
        self.memory = np.zeros((0, 1))


def theta_to_yaml(theta, hidden: int = HIDDEN) -> str:
    """``theta`` (D,) as YAML, ``name: value`` in the layout's order."""
    return named_to_yaml(mlp_layout(hidden).names, theta)


def theta_from_yaml(path, hidden: int = HIDDEN) -> np.ndarray:
    """The parameters (D,) a file of :func:`theta_to_yaml` holds; ValueError unless it names every one, finite."""
    return named_from_yaml(mlp_layout(hidden).names, path, f"the parameters of an MLP of {hidden} hidden units")
