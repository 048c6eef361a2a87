"""The ``sim`` group: the backend of a job's evaluation episodes (tuning always runs kinematic)."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import ClassVar

from sim import PROFILES, run_episode
from sim.physics import PhysicsSettings

from .errors import ConfigError, positive

Profile = StrEnum("Profile", list(PROFILES))


@dataclass
class Kinematic:
    """Exact differential-drive kinematics with geometric contact."""

    profile: Profile = Profile.ideal
    dt_s: float = 0.1
    backend: ClassVar[str] = "kinematic"

    def __post_init__(self):
        positive("sim.dt_s", self.dt_s)

    def episode(self, policy, arena, *, seed: int, start, sensors):
        """One ``sim.Episode`` of ``policy`` from ``start`` (x, y, heading_rad)."""
        return run_episode(
            policy,
            arena,
            backend=self.backend,
            seed=seed,
            dt_s=self.dt_s,
            sensors=sensors,
            profile=str(self.profile),
            start=start,
            physics=self.physics(),
        )

    def physics(self) -> PhysicsSettings | None:
        """The backend's physics settings (none for kinematics)."""
        return None


@dataclass
class PyBullet(Kinematic):
    """PyBullet physics: the robot as a rigid body on motor-driven wheels."""

    physics_hz: float = PhysicsSettings.physics_hz
    solver_iterations: int = PhysicsSettings.solver_iterations
    backend: ClassVar[str] = "pybullet"

    def __post_init__(self):
        super().__post_init__()
        positive("sim.physics_hz", self.physics_hz)
        steps = self.physics_hz * self.dt_s
        if abs(steps - round(steps)) > 1e-6:
            raise ConfigError(f"sim.dt_s ({self.dt_s}) must be a whole number of physics steps (1/{self.physics_hz} s)")
        if self.solver_iterations < 1:
            raise ConfigError(f"sim.solver_iterations must be >= 1, got {self.solver_iterations}")

    def physics(self) -> PhysicsSettings:
        return PhysicsSettings(physics_hz=self.physics_hz, solver_iterations=self.solver_iterations)
