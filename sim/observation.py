"""What a policy sees, defined once: the observation's fields, their shapes and units, and where the
compiled closed loop keeps each in a robot's row.

A Python policy gets a dict of arrays, one entry per field; a compiled step (``sim.closed_loop``) gets
robot b's row ``obs`` (RANGES + S,) and reads it by these names (``obs[GOAL_BEARING]``,
``obs[RANGES:]``):

================  =====  ==========================================================  ===============
field             shape  what (unit)                                                 row
================  =====  ==========================================================  ===============
d_f, d_l, d_r     (B,)   the front, left and right inputs: the nearest echo of each  D_F, D_L, D_R
                         sensor group, clipped to 150 (cm)
goal_bearing_rad  (B,)   the goal's bearing in the robot's frame, positive to the     GOAL_BEARING
                         left (rad)
goal_distance_cm  (B,)   the distance to the goal's centre (cm)                      GOAL_DISTANCE
x_cm, y_cm,       (B,)   the pose (cm, rad): for the policies that know the map or    X, Y, HEADING
heading_rad              keep one (the T1-SFLS ignores it)
ranges            (B, S) every sensor's reading (cm; NaN: no echo); in the compiled  RANGES ...
                         row only for a step that reads ranges, NaN otherwise
================  =====  ==========================================================  ===============

The control step is the episode's ``dt_s`` (s), given to a policy when it is built.
"""

from __future__ import annotations

import numpy as np

FIELDS = ("d_f", "d_l", "d_r", "goal_bearing_rad", "goal_distance_cm", "x_cm", "y_cm", "heading_rad")
D_F, D_L, D_R, GOAL_BEARING, GOAL_DISTANCE, X, Y, HEADING = range(len(FIELDS))
RANGES = len(FIELDS)  # the first range in a row


def rows(obs: dict) -> np.ndarray:
    """The observation dict of B robots as compiled rows, (B, RANGES + S) float64."""
    bearing = np.asarray(obs["goal_bearing_rad"], dtype=np.float64).reshape(-1)
    ranges = np.asarray(obs["ranges"], dtype=np.float64).reshape(bearing.shape[0], -1)
    packed = np.empty((bearing.shape[0], RANGES + ranges.shape[1]))
    for k, key in enumerate(FIELDS):
        packed[:, k] = np.asarray(obs[key], dtype=np.float64).reshape(-1)
    packed[:, RANGES:] = ranges
    return packed
