"""One robot in one arena, behind the same three calls in either backend.

``observe(model, rng) -> (obs, clearance_cm)``, ``drive(v_r, v_l, dt_s) ->
touched`` (nominal motor speeds, cm/s, held for one control step) and
``pose()``.  The profile's motor lag is applied by the caller (it is the
same in both); its wheel radii and axle act inside the backend: as scaled
ground speeds in the kinematic one, as the built wheels in PyBullet.
"""

from __future__ import annotations

import numpy as np

from .arena import Arena
from .kinematic import KinematicWorld, advance
from .profiles import RobotProfile
from .robot import Robot

BACKENDS = ("kinematic", "pybullet")


class KinematicRobot:
    """The kinematic backend for one robot (exact arcs; contact = the disc touching anything)."""

    def __init__(self, env: Arena, *, start, robot: Robot, profile: RobotProfile):
        self.world = KinematicWorld([env])
        self.robot, self.profile = robot, profile
        self.state = np.array([env.start if start is None else start], dtype=np.float64)
        self._arena_of = np.zeros(1, dtype=np.int64)
        self.t_s = 0.0

    def pose(self) -> np.ndarray:
        return self.state[0].copy()

    def observe(self, model, rng=None):
        self.world.update_moving(self.t_s)
        obs, clear = self.world.observe(self.state, self._arena_of, model, self.robot.radius_cm, rng)
        return obs, float(clear[0])

    def drive(self, v_r_cm_s: float, v_l_cm_s: float, dt_s: float) -> bool:
        p = self.profile
        advance(
            self.state,
            np.array([v_r_cm_s * p.wheel_scale_right]),
            np.array([v_l_cm_s * p.wheel_scale_left]),
            dt_s,
            self.robot.axle_length_cm * p.axle_scale,
        )
        self.t_s += dt_s
        return False  # contact is read from the clearance at the next observation

    def close(self) -> None:
        pass


def make_robot(backend: str, env: Arena, *, start=None, robot: Robot, profile: RobotProfile, physics=None):
    """The backend's robot: ``KinematicRobot`` or ``sim.physics.PhysicsWorld`` (``physics``: its settings)."""
    if backend == "kinematic":
        return KinematicRobot(env, start=start, robot=robot, profile=profile)
    if backend == "pybullet":
        from .physics import PhysicsSettings, PhysicsWorld  # PyBullet loads only when asked for

        return PhysicsWorld(env, start=start, robot=robot, profile=profile, settings=physics or PhysicsSettings())
    raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
