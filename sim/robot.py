"""The Khepera III (K-Team): geometry, wheels and sensors.

Geometry and wheels from the Webots Khepera3 model; sensor headings and
ranges from K-Team's documentation as docs/paper.md lists them.
Headings are in the robot frame: 0 = forward, positive = left (counter-clockwise).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Sensor:
    name: str
    kind: str  # "ultrasonic" or "infrared"
    heading_deg: float
    min_range_cm: float
    max_range_cm: float


@dataclass(frozen=True)
class Robot:
    diameter_cm: float
    height_cm: float
    wheel_radius_cm: float
    axle_length_cm: float
    v_min_cm_s: float
    v_max_cm_s: float
    sensors: tuple[Sensor, ...]

    @property
    def radius_cm(self) -> float:
        return self.diameter_cm / 2

    def min_turn_radius_cm(self) -> float:
        """Smallest turning radius (L / 2)(v_r + v_l) / (v_r - v_l) at the wheel limits."""
        lo, hi = self.v_min_cm_s, self.v_max_cm_s
        return self.axle_length_cm / 2 * (hi + lo) / (hi - lo)

    def sensor_headings_rad(self) -> np.ndarray:
        return np.radians([s.heading_deg for s in self.sensors])

    def sensor_index(self, name: str) -> int:
        return [s.name for s in self.sensors].index(name)


_US = [("us_left", 90.0), ("us_front_left", 46.1), ("us_front", 0.0), ("us_front_right", -46.2), ("us_right", -90.0)]
_IR = [
    ("ir_back_left", 129.2),
    ("ir_left", 76.7),
    ("ir_front_left", 42.8),
    ("ir_front_left_center", 13.3),
    ("ir_front_right_center", -13.4),
    ("ir_front_right", -42.9),
    ("ir_right", -76.8),
    ("ir_back_right", -129.2),
    ("ir_back", 180.0),
]

#: The Khepera III: diameter 13 cm, wheel radius 2.12 cm, axle 9.16 cm, wheel
#: speeds 6.7..16.7 cm/s (the paper's output range), five ultrasonic sensors
#: (20 cm to 4 m) and nine infrared sensors (up to about 30 cm).
KHEPERA3 = Robot(
    diameter_cm=13.0,
    height_cm=7.0,
    wheel_radius_cm=2.12,
    axle_length_cm=9.16,
    v_min_cm_s=6.7,
    v_max_cm_s=16.7,
    sensors=tuple(Sensor(n, "ultrasonic", h, 20.0, 400.0) for n, h in _US)
    + tuple(Sensor(n, "infrared", h, 0.0, 30.0) for n, h in _IR),
)
