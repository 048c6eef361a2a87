"""N robots stepped one control step at a time, each in its own episode: the core of the Gymnasium envs.

Each robot drives its own arena (several may share one) and keeps its own clock, so one robot can
start a new episode while the others drive on.  Sensing and the arcs are the kinematic backend's
compiled kernels, run over the robots in chunks on a pool of threads kept for the fleet's life.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numba import config, njit

from .bvh import clearance_in
from .kinematic import KinematicWorld, move
from .profiles import RobotProfile
from .robot import KHEPERA3, Robot
from .sensors import SensorModel, observation, scratch_for, sense


@njit(cache=True, nogil=True, error_model="numpy")
def step_kernel(state, motor, command, lag, scales, dt, axle, radius, sensors, world, noise, ranges, d, clear, lo, hi):
    """Robots ``lo <= b < hi``: the motor lag toward ``command`` (B, 2) cm/s, the exact arc, then sensing.

    ``lag``: the motor's first-order step (-1: none); ``scales``: the right and left wheel's ground speed per
    motor speed.  A robot with a NaN command does not move (it only senses: a fresh episode).  ``world``
    has one row per robot (:meth:`KinematicWorld.per_robot`).
    """
    scratch = scratch_for(world)
    for b in range(lo, hi):
        if not math.isnan(command[b, 0]):
            for w in range(2):
                motor[b, w] = command[b, w] if lag < 0 else motor[b, w] + lag * (command[b, w] - motor[b, w])
            move(state, b, motor[b, 0] * scales[0], motor[b, 1] * scales[1], dt, axle)
        x, y = state[b, 0], state[b, 1]
        sense(x, y, state[b, 2], b, radius, sensors, world, noise[b], ranges[b], d[b], scratch, False)
        clear[b] = clearance_in(world, b, x, y) - radius


class Fleet:
    """N robots, robot b in ``arenas[arena_of[b]]``, each with its own start, clock and motor state.

    Parameters
    ----------
    arenas : sequence of sim.Arena
    arena_of : (N,) int
    model : SensorModel
    profile : RobotProfile (its wheel radii, axle and motor lag; the sensor noise is the model's)
    dt_s : float, the control step (s)
    threads : int, optional, threads sensing runs on (default numba's); the results do not depend on it
    """

    def __init__(
        self,
        arenas,
        arena_of,
        model: SensorModel,
        profile: RobotProfile,
        *,
        robot: Robot = KHEPERA3,
        dt_s: float = 0.1,
        threads: int | None = None,
    ):
        self.arenas, self.arena_of = list(arenas), np.asarray(arena_of, dtype=np.int64)
        self.model, self.profile, self.robot, self.dt_s = model, profile, robot, float(dt_s)
        n = self.arena_of.shape[0]
        world = KinematicWorld(self.arenas)
        self.goals = world.goals[self.arena_of]
        self.n_steps = np.array([round(a.max_time_s / dt_s) for a in self.arenas], np.int64)[self.arena_of]
        self._world = world.per_robot(self.arena_of)
        self._track = world.track(self.dt_s * np.arange(int(self.n_steps.max()) + 1))
        self._movers = _mover_slots(self.arenas, self.arena_of)
        self.state = np.zeros((n, 3))
        self.motor = np.zeros((n, 2))
        self.step_count = np.zeros(n, dtype=np.int64)
        S = model.headings.shape[0]
        self.ranges, self.d, self.clear = np.empty((n, S)), np.empty((n, 3)), np.empty(n)
        self._lag = 1.0 - math.exp(-dt_s / profile.motor_tau_s) if profile.motor_tau_s > 0 else -1.0
        self._scales = np.array([profile.wheel_scale_right, profile.wheel_scale_left])
        self._threads = max(1, min(n, threads or config.NUMBA_NUM_THREADS))
        self._pool = ThreadPoolExecutor(self._threads - 1) if self._threads > 1 else None
        self._bounds = np.linspace(0, n, self._threads + 1).astype(np.int64)

    def __len__(self) -> int:
        return self.arena_of.shape[0]

    def step(self, command: np.ndarray, restart: np.ndarray, rng: np.random.Generator | None) -> dict:
        """One control step: robots in ``restart`` (N,) bool go back to their arena's start and only sense;
        the others drive ``command`` (N, 2) v_r, v_l cm/s (already within the wheel limits) for ``dt_s``, or,
        where it is NaN, hold still and sense again without their clocks moving.

        Returns the observation dict of every robot (``sim.sensors.observation``); ``clear`` (N,) cm holds
        each robot's clearance (< 0: a collision).
        """
        command = np.array(command, dtype=np.float64).reshape(len(self), 2)
        if restart.any():
            self.state[restart] = [self.arenas[a].start for a in self.arena_of[restart]]
            self.motor[restart] = 0.0
            self.step_count[restart] = 0
            command[restart] = np.nan
        self.step_count[~np.isnan(command[:, 0])] += 1
        self._place_movers()
        noise = self.model.draw_noise(rng, len(self))
        args = (self.state, self.motor, command, self._lag, self._scales, self.dt_s)
        args += (self.robot.axle_length_cm * self.profile.axle_scale, float(self.robot.radius_cm))
        args += (self.model.arrays, self._world, noise, self.ranges, self.d, self.clear)
        lo, hi = self._bounds[:-1], self._bounds[1:]
        others = [self._pool.submit(step_kernel, *args, int(a), int(b)) for a, b in zip(lo[1:], hi[1:])]
        step_kernel(*args, int(lo[0]), int(hi[0]))  # the first chunk on this thread
        for done in others:
            done.result()
        return observation(self.state, self.goals, self.d, self.ranges)

    def _place_movers(self) -> None:
        """Each robot's moving circles at the robot's own time."""
        robot, slot, arena, k = self._movers
        if robot.size:
            t = np.minimum(self.step_count[robot], self._track.shape[0] - 1)
            self._world.circles[robot, slot, :2] = self._track[t, arena, k]

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


def _mover_slots(arenas, arena_of) -> tuple[np.ndarray, ...]:
    """For every moving circle of every robot's arena: the robot, its row in the robot's circles, the arena
    and the mover's index there (four (M,) int arrays)."""
    rows = [(b, len(arenas[a].circles) + k, a, k) for b, a in enumerate(arena_of) for k in range(len(arenas[a].moving))]
    return tuple(np.array(c, dtype=np.int64) for c in zip(*rows)) if rows else (np.zeros(0, np.int64),) * 4
