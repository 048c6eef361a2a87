"""The batched kinematic backend: exact differential-drive arcs, sensing, contacts.

B robots, each in its own arena (several robots may share one), advance one
control step at a time.  Moving obstacles join the static circles at their
positions of the current time.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .bvh import Hierarchies, build_bvh, clearance_in
from .parallel import run_parallel
from .raycast import ArenaArrays, extend_boxes
from .sensors import SensorModel, observation, scratch_for, sense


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
def sense_all(state, arena_of, radius, sensors, world, noise, ranges, d, clear, inputs_only):
    """Sensing (``sim.sensors.sense``) and clearance (B,) cm of B robots, robot b in arena ``arena_of[b]``.

    ``inputs_only``: read only what d_f, d_l, d_r need (a runtime flag: passed as a constant, numba
    specializes on it and the exact cones measured three times slower).
    """
    scratch = scratch_for(world)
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
            scratch,
            inputs_only,
        )
        clear[b] = clearance_in(world, a, state[b, 0], state[b, 1]) - radius


@njit(cache=True, nogil=True, error_model="numpy")
def drive_kernel(
    state,
    arena_of,
    wheel,
    dt,
    axle,
    track,
    n_static,
    radius,
    sensors,
    inputs_only,
    world,
    poses,
    clear,
    d,
    first,
    last,
):
    """T open-loop steps of robots ``first <= b < last``, each sensing then advancing; see
    :meth:`KinematicWorld.drive`.

    ``inputs_only``: sense only what d_f, d_l, d_r need (a runtime flag: see :func:`sense_all`).
    ``world`` has one row per robot (:meth:`KinematicWorld.per_robot`): robot b's moving circles, from
    ``track`` (T + 1, A, M, 2) the centres per step and arena, go into row b after its ``n_static[b]`` static ones.
    Each robot runs start to end in one call, so robots can run on several threads.
    """
    T, S = wheel.shape[0], sensors.origin_dir.shape[0]
    noise = np.zeros(S)
    ranges = np.empty(S)
    inputs = np.empty(3)
    scratch = scratch_for(world)
    for b in range(first, last):
        a = arena_of[b]
        for t in range(T + 1):
            for k in range(world.n_circles[b] - n_static[b]):
                world.circles[b, n_static[b] + k, 0] = track[t, a, k, 0]
                world.circles[b, n_static[b] + k, 1] = track[t, a, k, 1]
            x, y = state[b, 0], state[b, 1]
            sense(x, y, state[b, 2], b, radius, sensors, world, noise, ranges, inputs, scratch, inputs_only)
            clear[t, b] = clearance_in(world, b, x, y) - radius
            for j in range(3):
                poses[t, b, j] = state[b, j]
                d[t, b, j] = inputs[j]
            if t < T:
                move(state, b, wheel[t, b, 0], wheel[t, b, 1], dt, axle)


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
        A = len(self.arenas)
        self.circles = np.zeros((A, max(1, max(s + m for s, m in zip(n_static, n_moving))), 3))
        self.n_circles = np.array([s + m for s, m in zip(n_static, n_moving)], dtype=np.int64)
        self.sizes = np.array([[a.width, a.height] for a in self.arenas])
        self.goals = np.array([a.goal for a in self.arenas], dtype=np.float64)
        for i, a in enumerate(self.arenas):
            self.circles[i, : n_static[i]] = a.circle_array()
        self._n_static = n_static
        self.packed = ArenaArrays(
            self.circles,
            self.n_circles,
            self.sizes,
            self.goals,
            np.arange(A, dtype=np.int64),
            *_box_hierarchies(arenas),
        )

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
        threads: int | None = None,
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
        Robots run on ``threads`` threads (default numba's), with the same
        results for any number.
        """
        wheel = np.ascontiguousarray(wheel_speeds, dtype=np.float64)
        T, B = wheel.shape[0], state.shape[0]
        if wheel.shape != (T, B, 2) or not np.isfinite(wheel).all():
            raise ValueError(f"wheel_speeds must be finite, shape (T, {B}, 2), got {wheel.shape}")
        arena_of = np.asarray(arena_of, dtype=np.int64)
        poses, clear, d = np.empty((T + 1, B, 3)), np.empty((T + 1, B)), np.empty((T + 1, B, 3))
        run_parallel(
            drive_kernel,
            B,
            state,
            arena_of,
            wheel,
            float(dt_s),
            float(axle_cm),
            self.track(t0_s + dt_s * np.arange(T + 1)),
            np.array([self._n_static[a] for a in arena_of], dtype=np.int64),
            float(radius_cm),
            model.arrays,
            True,  # it returns only the inputs
            self.per_robot(arena_of),
            poses,
            clear,
            d,
            threads=threads,
            chunks_per_thread=1,  # every robot runs T steps
        )
        return poses, clear, d

    def track(self, times: np.ndarray) -> np.ndarray:
        """The moving circles' centres (T, A, M, 2) cm at the given times (T,) s, per arena (zeros past its own)."""
        track = np.zeros((len(times), len(self.arenas), max(1, max(len(a.moving) for a in self.arenas)), 2))
        for i, a in enumerate(self.arenas):
            for k, mover in enumerate(a.moving):
                track[:, i, k] = mover.position(times)
        return track

    def per_robot(self, arena_of: np.ndarray) -> ArenaArrays:
        """The geometry with one row per robot (robot b's arena in row b, its circles its own copy), so each
        robot's moving circles can be placed independently (robots on several threads)."""
        self.update_moving(0.0)  # the radii of the moving circles
        w = self.packed
        rows = (w.circles[arena_of].copy(), w.n_circles[arena_of], w.sizes[arena_of], w.goals[arena_of], arena_of)
        return ArenaArrays(*rows, w.boxes, w.n_boxes, w.tree)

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
        sense_all(state, arena_of, float(radius_cm), model.arrays, self.packed, noise, ranges, d, clear, False)
        return observation(state, self.goals[arena_of], d, ranges), clear


def _box_hierarchies(arenas):
    """Every arena's static boxes, extended and in their hierarchy's order, padded: boxes (A, X, 8), n_boxes
    (A,); and their hierarchies (``sim.bvh.Hierarchies``), or None when no arena has one."""
    built = []
    for arena in arenas:
        boxes = extend_boxes(arena.box_array())
        order, nodes, links = build_bvh(boxes)
        built.append((boxes[order], nodes, links))
    A = len(built)
    X = max(1, max(len(b) for b, _, _ in built))
    N = max(1, max(len(n) for _, n, _ in built))
    boxes, nodes, links = np.zeros((A, X, 8)), np.zeros((A, N, 5)), np.zeros((A, N, 3), dtype=np.int64)
    for i, (b, n, k) in enumerate(built):
        boxes[i, : len(b)], nodes[i, : len(n)], links[i, : len(k)] = b, n, k
    counts = np.array([[len(b), len(n)] for b, n, _ in built], dtype=np.int64).reshape(-1, 2)
    tree = Hierarchies(nodes, links, counts[:, 1]) if counts[:, 1].any() else None
    return boxes, counts[:, 0], tree
