"""Policies from the controller config group."""

from __future__ import annotations

import numpy as np

from fuzzy import PAPER_INITIAL, PAPER_TUNED, Navigator
from sim import ExpertPolicy

from .baselines import Cherroun2013, Faisal2013

FUZZY = ("t1sfls", "fwdo", "fwdo_paper")


def navigator(controller: dict, theta: np.ndarray) -> Navigator:
    return Navigator(theta, gain_per_rad=controller["gain_per_rad"], defuzz=controller["defuzz"],
                     and_op=controller["and_op"])


def fixed_theta(controller: dict) -> np.ndarray | None:
    """The parameters of a fuzzy controller that needs no tuning (None for fwdo and the others)."""
    return {"t1sfls": PAPER_INITIAL, "fwdo_paper": PAPER_TUNED}.get(controller["name"])


def policy(controller: dict, arena, theta: np.ndarray | None = None):
    """The policy of the controller config; ``theta`` for the fuzzy ones (tuned, for fwdo)."""
    name = controller["name"]
    if name in FUZZY:
        return navigator(controller, fixed_theta(controller) if theta is None else theta)
    if name == "expert":
        return ExpertPolicy(arena)
    return Faisal2013() if name == "faisal2013" else Cherroun2013()
