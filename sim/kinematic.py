"""The batched kinematic backend: exact differential-drive arcs, sensing, contacts.

B robots, each in its own arena (several robots may share one), advance one
control step at a time.  Moving obstacles join the static circles at their
positions of the current time.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .raycast import ArenaArrays, clearance, extend_boxes
from .sensors import SensorModel, observation, sense


@njit(cache=True, inline="always", error_model="numpy")
def move(state, b, v_r, v_l, dt, axle):
    """Exact arc of robot b: state[b] = x, y, heading advanced in place by wheel speeds (cm/s) for dt s.

    v = (v_r + v_l) / 2 and omega = (v_r - v_l) / axle; the robot follows a
    circle of radius v / omega (a straight line when omega = 0).
    """
    v = 0.5 * (v_r + v_l)
    w = (v_r - v_l) / axle
    th = state[b, 2]
    if abs(w) < 1e-12:
        state[b, 0] += v * dt * math.cos(th)
        state[b, 1] += v * dt * math.sin(th)
    else:
        rad = v / w
        state[b, 0] += rad * (math.sin(th + w * dt) - math.sin(th))
        state[b, 1] -= rad * (math.cos(th + w * dt) - math.cos(th))
    state[b, 2] = (th + w * dt + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, error_model="numpy")
def advance(state, v_r, v_l, dt, axle):
    """Exact arcs of B robots (:func:`move`): state (B, 3), wheel speeds (B,) cm/s."""
    for b in range(state.shape[0]):
        move(state, b, v_r[b], v_l[b], dt, axle)


@njit(cache=True, error_model="numpy")
def sense_all(state, arena_of, radius, sensors, world, noise, ranges, d, clear):
    """Sensing (``sim.sensors.sense``) and clearance (B,) cm of B robots, robot b in arena ``arena_of[b]``."""
    circle_idx = np.empty(world.circles.shape[1], dtype=np.int64)
    box_idx = np.empty(world.boxes.shape[1], dtype=np.int64)
    for b in range(state.shape[0]):
        a = arena_of[b]
        sense(
            state[b, 0],
            state[b, 1],
            state[b, 2],
            a,
            radius,
            sensors,
            world,
            noise[b],
            ranges[b],
            d[b],
            circle_idx,
            box_idx,
        )
        clear[b] = (
            clearance(
                state[b, 0],
                state[b, 1],
                world.circles[a],
                world.n_circles[a],
                world.boxes[a],
                world.n_boxes[a],
                world.sizes[a, 0],
                world.sizes[a, 1],
            )
            - radius
        )


@njit(cache=True, error_model="numpy")
def drive_kernel(state, arena_of, wheel, dt, axle, track, n_static, radius, sensors, world, poses, clear, d):
    """T open-loop steps of B robots, each sensing then advancing; see :meth:`KinematicWorld.drive`.

    ``track`` (T + 1, A, M, 2): the moving circles' centres per step, written
    into ``world.circles`` after each arena's ``n_static`` static ones.
    """
    B, S = state.shape[0], sensors.origin_dir.shape[0]
    noise = np.zeros((B, S))
    ranges = np.empty((B, S))
    circles = world.circles
    for t in range(wheel.shape[0] + 1):
        for a in range(track.shape[1]):
            for k in range(world.n_circles[a] - n_static[a]):
                circles[a, n_static[a] + k, 0] = track[t, a, k, 0]
                circles[a, n_static[a] + k, 1] = track[t, a, k, 1]
        sense_all(state, arena_of, radius, sensors, world, noise, ranges, d[t], clear[t])
        poses[t] = state
        if t < wheel.shape[0]:
            advance(state, wheel[t, :, 0], wheel[t, :, 1], dt, axle)


class KinematicWorld:
    """Geometry of one or more arenas packed for the kernels.

    Parameters
    ----------
    arenas : sequence of sim.Arena
    """

    def __init__(self, arenas):
        self.arenas = list(arenas)
        n_static = [len(a.circles) for a in self.arenas]
        n_moving = [len(a.moving) for a in self.arenas]
        n_boxes = [len(a.boxes) for a in self.arenas]
        A = len(self.arenas)
        self.circles = np.zeros((A, max(1, max(s + m for s, m in zip(n_static, n_moving))), 3))
        self.boxes = np.zeros((A, max(1, max(n_boxes)), 8))  # extended: see sim.raycast.extend_boxes
        self.n_circles = np.array([s + m for s, m in zip(n_static, n_moving)], dtype=np.int64)
        self.n_boxes = np.array(n_boxes, dtype=np.int64)
        self.sizes = np.array([[a.width, a.height] for a in self.arenas])
        self.goals = np.array([a.goal for a in self.arenas], dtype=np.float64)
        for i, a in enumerate(self.arenas):
            self.circles[i, : n_static[i]] = a.circle_array()
            self.boxes[i, : n_boxes[i]] = extend_boxes(a.box_array())
        self._n_static = n_static
        self.packed = ArenaArrays(self.circles, self.n_circles, self.boxes, self.n_boxes, self.sizes, self.goals)

    def update_moving(self, t_s: float) -> None:
        """Place every moving obstacle at its position at time ``t_s``."""
        for i, a in enumerate(self.arenas):
            for k, mover in enumerate(a.moving):
                self.circles[i, self._n_static[i] + k, :2] = mover.position(t_s)
                self.circles[i, self._n_static[i] + k, 2] = mover.r

    def drive(
        self,
        state,
        arena_of,
        wheel_speeds,
        model: SensorModel,
        *,
        dt_s: float,
        radius_cm: float,
        axle_cm: float,
        t0_s: float = 0.0,
    ):
        """Compiled open loop: B robots hold the given wheel speeds, sensing every step.

        Parameters
        ----------
        state : (B, 3) x, y, heading at ``t0_s``; advanced in place.
        arena_of : (B,) int
        wheel_speeds : (T, B, 2) v_r, v_l cm/s per step (ground speeds).
        model : the sensor model (noiseless here).

        Returns
        -------
        poses (T + 1, B, 3), clearance (T + 1, B) cm and inputs d (T + 1, B, 3)
        (d_f, d_l, d_r) at every step, the last after the final move.
        No stopping on contact: this is the simulator's hot loop with no
        Python in it (a trivial policy), for benchmarks and open-loop studies.
        """
        wheel = np.ascontiguousarray(wheel_speeds, dtype=np.float64)
        T, B = wheel.shape[0], state.shape[0]
        if wheel.shape != (T, B, 2) or not np.isfinite(wheel).all():
            raise ValueError(f"wheel_speeds must be finite, shape (T, {B}, 2), got {wheel.shape}")
        times = t0_s + dt_s * np.arange(T + 1)
        track = np.zeros((T + 1, len(self.arenas), max(1, max(len(a.moving) for a in self.arenas)), 2))
        for i, a in enumerate(self.arenas):
            for k, mover in enumerate(a.moving):
                track[:, i, k] = mover.position(times)
                self.circles[i, self._n_static[i] + k, 2] = mover.r
        poses, clear, d = np.empty((T + 1, B, 3)), np.empty((T + 1, B)), np.empty((T + 1, B, 3))
        drive_kernel(
            state,
            np.asarray(arena_of, dtype=np.int64),
            wheel,
            float(dt_s),
            float(axle_cm),
            track,
            np.array(self._n_static, dtype=np.int64),
            float(radius_cm),
            model.arrays,
            self.packed,
            poses,
            clear,
            d,
        )
        return poses, clear, d

    def observe(self, state, arena_of, model: SensorModel, radius_cm: float, rng: np.random.Generator | None = None):
        """Observations of B robots and their clearance (B,) cm.

        A dict of (B,) arrays ``d_f``, ``d_l``, ``d_r``, ``goal_bearing_rad``,
        ``goal_distance_cm``, ``x_cm``, ``y_cm``, ``heading_rad`` and
        ``ranges`` (B, 14).
        """
        B, S = state.shape[0], model.headings.shape[0]
        noise = model.draw_noise(rng, B)
        ranges = np.empty((B, S))
        d = np.empty((B, 3))
        clear = np.empty(B)
        sense_all(state, arena_of, float(radius_cm), model.arrays, self.packed, noise, ranges, d, clear)
        return observation(state, self.goals[arena_of], d, ranges), clear
