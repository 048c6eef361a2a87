"""The navigator: the T1-SFLS with rule 1 read as the goal-seeking rule.

The paper's rule base only avoids obstacles, yet its robot reaches a known
goal.  We read rule 1 (all inputs Far) as the goal-seeking rule: its
consequent is not the fixed (High, Low) left turn of Table 1 but a
goal-tracking command that turns toward the goal in proportion to the heading
error, within the wheel limits::

    turn = clip(gain_per_rad * goal_bearing_rad, -1, 1)
    v_r  = v_max - max(0, -turn) * (v_max - v_min)
    v_l  = v_max - max(0,  turn) * (v_max - v_min)

(a goal dead ahead gives full speed on both wheels; a goal to the left slows
the left wheel).  The command is weighted by rule 1's firing strength like any
rule consequent.  With ``defuzz="weighted_average"`` it takes the place of the
rule's consequent centres in equation 8.  With ``defuzz="centroid"`` rule 1
leaves the aggregation; the crisp output mixes the goal command and the
centroid of the other rules' aggregated sets, weighted by rule 1's firing
strength and by the largest firing strength among the other rules.

``fuzzy.evaluate`` stays the plain controller of Table 1.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from . import _kernels
from .engine import compile_controller, validate_inputs
from .params import OUTPUT_RANGE_CM_S
from .rules import PAPER_RULES, parse_rules

OBSERVATION_KEYS = ("d_f", "d_l", "d_r", "goal_bearing_rad", "goal_distance_cm")
navigate = _kernels.navigate  # the compiled navigator of one robot, for a compiled loop (numba)


def goal_command(goal_bearing_rad, gain_per_rad: float) -> np.ndarray:
    """The goal tracker's wheel speeds, shape (B, 2) columns v_r, v_l in cm/s."""
    v_min, v_max = OUTPUT_RANGE_CM_S
    turn = np.clip(gain_per_rad * np.asarray(goal_bearing_rad, dtype=np.float64), -1.0, 1.0)
    span = v_max - v_min
    return np.stack([v_max - np.maximum(0.0, -turn) * span, v_max - np.maximum(0.0, turn) * span], axis=-1)


class Navigator:
    """A policy: observations (dict of (B,) arrays) -> wheel speeds (v_r, v_l) in cm/s.

    Parameters
    ----------
    theta : array_like, shape (30,) or (B, 30)
        One controller for every robot, or one per robot (a population driving
        B robots at once).
    gain_per_rad : float
        Goal tracker gain: the turn saturates at a heading error of 1 / gain rad.
    defuzz, and_op, resolution, rules
        As in :func:`fuzzy.evaluate`.
    goal_rule : str
        Antecedent letters (d_f d_l d_r) of the goal-seeking rule.
    """

    def __init__(
        self,
        theta,
        *,
        gain_per_rad: float = 2.0,
        defuzz: str = "weighted_average",
        and_op: str = "min",
        resolution: int = 1001,
        rules=PAPER_RULES,
        goal_rule: str = "FFF",
    ):
        if not np.isfinite(gain_per_rad) or gain_per_rad <= 0:
            raise ValueError(f"gain_per_rad must be a positive number, got {gain_per_rad!r}")
        self.rules = parse_rules(rules)
        self.controller = compile_controller(
            theta, rules=self.rules, defuzz=defuzz, and_op=and_op, resolution=resolution
        )
        self.per_robot = np.asarray(theta).ndim == 2
        self.gain_per_rad = float(gain_per_rad)
        self.goal_rule = self.rules.index_of(goal_rule)

    def kernel_params(self):
        """The parameters of :func:`navigate` (a ``NavigatorParams``), or None in centroid mode: what a
        compiled loop needs to drive this navigator (``sim.policies.navigator`` builds its step on them)."""
        c = self.controller
        if c.defuzz != "weighted_average":
            return None
        firing = _kernels.Firing(c.input_params, bool(c.fast_pow), c.rules.antecedents, c.and_op == "product")
        v_min, v_max = OUTPUT_RANGE_CM_S
        params = _kernels.NavigatorParams(
            firing,
            c.rules.consequents,
            c.output_centres,
            int(self.goal_rule),
            self.gain_per_rad,
            v_min,
            v_max,
            0.5 * (v_min + v_max),
        )
        return params

    def __call__(self, obs: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """Wheel speeds for a batch of observations.

        Parameters
        ----------
        obs : mapping with (B,) arrays ``d_f``, ``d_l``, ``d_r`` (cm),
            ``goal_bearing_rad`` (robot frame, positive to the left) and
            ``goal_distance_cm``.

        Returns
        -------
        (v_r, v_l) : two (B,) arrays in cm/s, inside 6.7..16.7.
        """
        missing = [k for k in OBSERVATION_KEYS if k not in obs]
        if missing:
            raise ValueError(f"observation lacks {missing}")
        distances = np.stack([np.asarray(obs[k], dtype=np.float64).reshape(-1) for k in ("d_f", "d_l", "d_r")], -1)
        bearing = np.asarray(obs["goal_bearing_rad"], dtype=np.float64).reshape(-1)
        if bearing.shape[0] != distances.shape[0] or not np.isfinite(bearing).all():
            raise ValueError("goal_bearing_rad must be finite and of the same length as d_f, d_l, d_r")
        batch = distances.shape[0]
        if self.per_robot and batch != self.controller.n_candidates:
            raise ValueError(f"{batch} observations for {self.controller.n_candidates} per-robot controllers")
        cmd = goal_command(bearing, self.gain_per_rad)
        if self.per_robot:  # robot b has its own controller: P = B candidates, one input each
            x = validate_inputs(distances[:, None, :], batch, clip=False)  # the kernel checks and clips
            out = self.controller.infer(x, goal_rule=self.goal_rule, goal_cmd=cmd[:, None, :])[:, 0]
        else:
            x = validate_inputs(distances, 1, clip=False)
            out = self.controller.infer(x, goal_rule=self.goal_rule, goal_cmd=cmd[None])[0]
        out = np.clip(out, *OUTPUT_RANGE_CM_S)  # the wheels' limits (a preset may sit outside the bounds)
        return out[:, 0], out[:, 1]
