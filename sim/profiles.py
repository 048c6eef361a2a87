"""Robot profiles: the nominal robot, and one with explicit, seeded imperfections.

``ideal`` is the nominal Khepera III; ``noise_2cm``, ``noise_5cm`` and ``noise_10cm`` are it with that much
Gaussian noise on its ultrasonic ranges.  ``khepera_real`` stands in for the
paper's real robot (Tables 10-11 set simulation against experiment, 4.9-6.8 %
apart): a robot whose wheels and motors are not quite what the controller
assumes.  Each imperfection is a field, so its share of a gap can be shown by
switching it alone:

- ``wheel_scale_right``, ``wheel_scale_left``: actual / nominal wheel radius
  (default draw: +-0.5 % uniform per wheel, seeded);
- ``axle_scale``: actual / nominal axle length (contact points wider than
  the nominal 9.16 cm; default +5 %);
- ``motor_tau_s``: first-order motor lag (default 0.05 s);
- ``us_noise_sd_cm``, ``us_dropout``: ultrasonic range noise and lost echoes
  (default 1 cm, 2 %).

Measured elsewhere: a +-0.5 % wheel mismatch alone gives 2-12 % path
differences over 20 s and a 10 % axle error 5-10 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True)
class RobotProfile:
    name: str = "ideal"
    wheel_scale_right: float = 1.0
    wheel_scale_left: float = 1.0
    axle_scale: float = 1.0
    motor_tau_s: float = 0.0
    us_noise_sd_cm: float = 0.0
    us_dropout: float = 0.0

    def __post_init__(self):
        for field in (
            "wheel_scale_right",
            "wheel_scale_left",
            "axle_scale",
            "motor_tau_s",
            "us_noise_sd_cm",
            "us_dropout",
        ):
            value = getattr(self, field)
            if isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool):
                object.__setattr__(self, field, float(value))  # plain floats: reprs and URDF text stay clean
            else:
                raise ValueError(f"{field} must be a number, got {value!r}")
        for field in ("wheel_scale_right", "wheel_scale_left", "axle_scale"):
            value = getattr(self, field)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{field} must be > 0, got {value!r}")
        for field in ("motor_tau_s", "us_noise_sd_cm"):
            value = getattr(self, field)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{field} must be >= 0, got {value!r}")
        if not 0 <= self.us_dropout < 1:
            raise ValueError(f"us_dropout must be in [0, 1), got {self.us_dropout!r}")

    @property
    def is_ideal(self) -> bool:
        return self == replace(RobotProfile(), name=self.name)

    def wheel_speeds(self, v_r_cmd, v_l_cmd, v_r_now, v_l_now, dt_s: float):
        """Actual wheel surface speeds over a step: the motor lag, then the wheel radii.

        Returns (v_r_motor, v_l_motor, v_r_ground, v_l_ground): the lagged motor
        state (nominal cm/s, to carry to the next step) and the ground speeds.
        """
        if self.motor_tau_s > 0:
            k = 1.0 - math.exp(-dt_s / self.motor_tau_s)
            v_r_now = v_r_now + k * (v_r_cmd - v_r_now)
            v_l_now = v_l_now + k * (v_l_cmd - v_l_now)
        else:
            v_r_now, v_l_now = v_r_cmd, v_l_cmd
        return v_r_now, v_l_now, v_r_now * self.wheel_scale_right, v_l_now * self.wheel_scale_left


#: the ideal robot whose ultrasonic ranges carry Gaussian noise of this standard deviation (cm), no dropout:
#: the sensor-noise levels of experiment=type2
NOISE_PROFILES = {"noise_2cm": 2.0, "noise_5cm": 5.0, "noise_10cm": 10.0}
PROFILES = ("ideal", "khepera_real", *NOISE_PROFILES)


def robot_profile(name: str = "ideal", *, seed: int = 0, **overrides) -> RobotProfile:
    """``ideal``, ``khepera_real`` (its wheel mismatch drawn from ``seed``) or a sensor-noise level of
    :data:`NOISE_PROFILES`; fields overridable."""
    if name == "ideal":
        return replace(RobotProfile(name="ideal"), **overrides)
    if name in NOISE_PROFILES:
        return replace(RobotProfile(name=name, us_noise_sd_cm=NOISE_PROFILES[name]), **overrides)
    if name == "khepera_real":
        rng = np.random.default_rng(seed)
        mismatch = rng.uniform(-0.005, 0.005, 2)
        base = RobotProfile(
            name="khepera_real",
            wheel_scale_right=1.0 + mismatch[0],
            wheel_scale_left=1.0 + mismatch[1],
            axle_scale=1.05,
            motor_tau_s=0.05,
            us_noise_sd_cm=1.0,
            us_dropout=0.02,
        )
        return replace(base, **overrides)
    raise ValueError(f"robot profile must be one of {', '.join(PROFILES)}, got {name!r}")
