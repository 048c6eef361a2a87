"""What the sensor-based baselines share: the 14 readings as obstacle points, free corridors, wheel commands,
boundary following, and the NumPy form of a compiled step.

All geometry is in the robot frame (cm; x forward, y left; angles in rad, positive left).  A reading is
the distance from the robot's surface to the nearest echo along the sensor's heading; a reading at the
sensor's maximum range is no echo.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..closed_loop import by_signature
from ..observation import GOAL_BEARING, GOAL_DISTANCE, HEADING, X, Y, rows
from ..robot import KHEPERA3


def require(arguments: dict, at_least_zero: tuple[str, ...] = ()) -> None:
    """Raise ValueError naming the first of a policy constructor's ``arguments`` (its ``locals()``) that is
    not finite and > 0, or, for those named in ``at_least_zero`` (weights), not finite and >= 0: the
    constructor refuses what it cannot drive with."""
    for name, value in arguments.items():
        if name in ("self", "__class__"):
            continue
        if name in at_least_zero and not (math.isfinite(value) and value >= 0):
            raise ValueError(f"{name} must be a finite weight >= 0, got {value}")
        if name not in at_least_zero and not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be > 0 and finite, got {value}")


def require_following(want_cm: float, lost_cm: float) -> None:
    """Raise ValueError unless the boundary is lost (``lost_cm``) farther out than it is kept (``want_cm``)."""
    if lost_cm <= want_cm:
        raise ValueError(f"lost_cm must exceed want_cm ({want_cm}), got {lost_cm}")


class Ranging(NamedTuple):
    """The sensors: ``cos_h``, ``sin_h`` (S,) their headings' cosine and sine; ``max_range`` (S,) cm;
    ``radius`` (cm) the robot's; ``v_max`` (cm/s) its top wheel speed; ``half_axle`` (cm); ``gain``
    (1/s per rad) the turn rate per rad of heading error."""

    cos_h: np.ndarray
    sin_h: np.ndarray
    max_range: np.ndarray
    radius: float
    v_max: float
    half_axle: float
    gain: float


def khepera_ranging(gain_per_rad: float = 2.5) -> Ranging:
    """The Khepera III's 14 sensors and wheels, turning in place (wheels over -v_max..v_max)."""
    headings = KHEPERA3.sensor_headings_rad().astype(np.float64)
    return Ranging(
        np.cos(headings),
        np.sin(headings),
        np.array([s.max_range_cm for s in KHEPERA3.sensors], dtype=np.float64),
        KHEPERA3.radius_cm,
        KHEPERA3.v_max_cm_s,
        KHEPERA3.axle_length_cm / 2,
        float(gain_per_rad),
    )


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def wrap(angle):
    """``angle`` (rad) in [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def steer(phi, slow, g):
    """Wheel speeds (v_r, v_l) cm/s that turn toward direction ``phi`` (rad) and drive at ``slow`` (0..1) of the
    top speed when it lies ahead (none when it lies abeam or behind: the robot turns in place)."""
    forward = g.v_max * max(math.cos(phi), 0.0) * slow
    spin = g.gain * phi * g.half_axle
    scale = max(1.0, (forward + abs(spin)) / g.v_max)  # the turn keeps priority within the wheels' range
    return (forward + spin) / scale, (forward - spin) / scale


@njit(cache=True, inline="always", error_model="numpy")
def steer_either_way(phi, slow, g):
    """Like :func:`steer`, but a direction behind (more than 90 deg off) is driven backward: the robot turns
    its back toward ``phi`` instead of its front, so it starts moving that way at once."""
    if abs(phi) <= 0.5 * math.pi:
        return steer(phi, slow, g)
    v_r, v_l = steer(wrap(phi + math.pi), slow, g)
    forward, spin = 0.5 * (v_r + v_l), 0.5 * (v_r - v_l)
    return spin - forward, -spin - forward


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def arc(speed, radius_cm, side, g):
    """Wheel speeds for a circle of ``radius_cm`` (centre to centre) at ``speed`` cm/s, turning left for side +1."""
    k = side * g.half_axle / radius_cm
    return speed * (1.0 + k), speed * (1.0 - k)


# stall_watch's memory slots, from its ``at``: x and y at the last check, steps since, escape steps left, escape side
STALL_X, STALL_Y, STALL_STEPS, STALL_ESCAPE, STALL_SIDE = range(5)
STALL_SLOTS = 5


@njit(cache=True, inline="always", error_model="numpy")
def stall_watch(x, y, m, at, window, stall_cm, escape):
    """Oscillation detection on the memory slots ``m[at + STALL_X ...]`` (:data:`STALL_SLOTS` of them): every
    ``window`` steps, a robot that moved under ``stall_cm`` since the last check (and is not escaping) starts
    an escape of ``escape`` steps on the other side than the last."""
    m[at + STALL_STEPS] += 1.0
    if m[at + STALL_STEPS] >= window:
        moved = math.sqrt((x - m[at + STALL_X]) ** 2 + (y - m[at + STALL_Y]) ** 2)
        if moved < stall_cm and m[at + STALL_ESCAPE] <= 0.0:
            m[at + STALL_ESCAPE] = escape
            m[at + STALL_SIDE] = -1.0 if m[at + STALL_SIDE] > 0.0 else 1.0
        m[at + STALL_X], m[at + STALL_Y], m[at + STALL_STEPS] = x, y, 0.0


@njit(cache=True, inline="always", error_model="numpy")
def nearest_echo(g, ranges):
    """The nearest echo: its reading (cm from the surface; inf: none) and its direction (rad)."""
    best, angle = math.inf, 0.0
    for i in range(ranges.shape[0]):
        if ranges[i] < g.max_range[i] and ranges[i] < best:
            best, angle = ranges[i], math.atan2(g.sin_h[i], g.cos_h[i])
    return best, angle


@njit(cache=True, inline="always", error_model="numpy")
def nearest_on_side(g, ranges, side, guard_cm):
    """The nearest echo on ``side`` (+1: left), the boundary being followed; an echo straight ahead or on the
    other side counts only when nearer than ``guard_cm`` (a corner to turn away from, something to keep off).
    Returns its reading (cm from the surface; inf: none) and direction (rad)."""
    best, angle = math.inf, 0.0
    for i in range(ranges.shape[0]):
        if ranges[i] >= g.max_range[i] or ranges[i] >= best:
            continue
        if side * g.sin_h[i] > 0.0 or ranges[i] < guard_cm:
            best, angle = ranges[i], math.atan2(g.sin_h[i], g.cos_h[i])
    return best, angle


@njit(cache=True, inline="always", error_model="numpy")
def free_distance(g, ranges, theta, half_width, cap):
    """How far (cm, at most ``cap``) the robot's centre can go along direction ``theta`` before a disc of
    ``half_width`` around it meets an echo point."""
    ux, uy = math.cos(theta), math.sin(theta)
    free = cap
    for i in range(ranges.shape[0]):
        if ranges[i] >= g.max_range[i]:
            continue
        r = ranges[i] + g.radius
        px, py = r * g.cos_h[i], r * g.sin_h[i]
        along, across = px * ux + py * uy, abs(px * uy - py * ux)
        if along > 0.0 and across < half_width:
            free = min(free, max(along - math.sqrt(half_width * half_width - across * across), 0.0))
    return free


@njit(cache=True, inline="always", error_model="numpy")
def seen_free(g, ranges, theta, half_angle):
    """How far (cm from the surface) the sensors looking within ``half_angle`` (rad) of direction ``theta`` see
    free: the least of their readings (no echo reads the sensor's range), 0 when none looks that way."""
    free, seen = math.inf, False
    ct, st = math.cos(theta), math.sin(theta)
    cos_half = math.cos(half_angle)
    for i in range(ranges.shape[0]):
        if g.cos_h[i] * ct + g.sin_h[i] * st >= cos_half:
            free, seen = min(free, ranges[i]), True
    return free if seen else 0.0


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def follow(reading, angle, side, want_cm, lost_cm, g):
    """Wheel speeds that follow the boundary at ``want_cm`` from the surface, keeping it on ``side`` (+1:
    left).  ``reading``, ``angle``: the nearest echo.  The robot drives along the tangent to the nearest echo,
    turned toward the boundary when farther than ``want_cm`` and away when nearer; with no echo within
    ``lost_cm`` (past a corner) it circles toward the side it followed, at the following distance."""
    if reading > lost_cm:
        return arc(0.7 * g.v_max, g.radius + want_cm, side, g)
    correction = min(max(0.08 * (reading - want_cm), -0.8), 0.8)
    phi = wrap(angle - side * (0.5 * math.pi) + side * correction)
    return steer(phi, min(max(reading / want_cm, 0.5), 1.0), g)


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def goal_position(obs):
    """The goal's position (cm) from the observation: the pose plus its distance along its bearing."""
    angle = obs[HEADING] + obs[GOAL_BEARING]
    return obs[X] + obs[GOAL_DISTANCE] * math.cos(angle), obs[Y] + obs[GOAL_DISTANCE] * math.sin(angle)


@njit(error_model="numpy", cache=True)  # run through by_signature (sim.closed_loop)
def _step_all(step, params, obs, memory, out):
    for b in range(obs.shape[0]):
        out[b, 2] = 0.0
        step(params, b, obs[b], memory[b], out[b])


class CompiledStepPolicy:
    """The NumPy form of a compiled step (``sim.closed_loop``): the observation dict packed into rows, one
    memory row per robot: ``step`` the compiled step, ``params`` its parameters (a NamedTuple with a
    ``ranging`` field), ``memory_size`` its row's length.  The wheels run over -v_max..v_max."""

    def __init__(self, step, params, memory_size: int):
        self.step, self.params, self.memory_size = step, params, int(memory_size)
        v_max = float(params.ranging.v_max)
        self.wheel_limits_cm_s = (-v_max, v_max)
        self.memory = np.zeros((0, self.memory_size))

    def compiled(self):
        return self.step, self.params, self.memory_size, True

    def reset(self, n_robots: int) -> None:
        self.memory = np.zeros((n_robots, self.memory_size))

    def __call__(self, obs):
        """(v_r, v_l, gave_up) (B,) each, from the observation dict of B robots."""
        bearing = np.asarray(obs["goal_bearing_rad"], dtype=np.float64).reshape(-1)
        if self.memory.shape[0] != bearing.shape[0]:
            self.reset(bearing.shape[0])
        packed = rows(obs)
        out = np.zeros((bearing.shape[0], 3))
        args = (self.step, self.params, packed, self.memory, out)
        stepper = getattr(self, "_stepper", None)
        if stepper is None or stepper[0] is not self.params:  # typing the arguments costs 0.2-0.6 ms: once
            stepper = self._stepper = (self.params, by_signature(_step_all, args))
        stepper[1](*args)
        return out[:, 0], out[:, 1], out[:, 2] > 0.0
