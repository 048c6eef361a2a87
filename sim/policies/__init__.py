"""Policies that are not fuzzy: observations (dict of (B,) arrays) -> wheel speeds (v_r, v_l) in cm/s.

``ExpertPolicy`` knows the static map (the ceiling of every comparison).
"""

from .expert import ExpertPolicy

__all__ = ["ExpertPolicy"]
