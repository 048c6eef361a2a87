"""The oracle: the ceiling of every level.  It knows the static map and every mover's track in time, plans in
space and time (``sim.oracle_search``: safe-interval A* over poses, moves forward and backward, turns in place
and waiting, at the control step and within the wheel limits), and drives the plan.

``plan_route(arena, pose, step, dt_s)`` returns a :class:`Plan` or raises :class:`Unsolvable` (one line).
It tries finer lattices with smaller margins in turn (``TIERS``) and keeps the first plan whose driven poses,
recomputed with the simulator's own arcs, keep clear of everything at every step.
``OraclePolicy`` drives it: the planned wheel speeds with a tracking correction, and a new plan from the
measured pose whenever the pose drifts from the plan (under PyBullet) or the plan runs out.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np
from numba import njit

from .arena import Arena, ArenaError
from .grid_planner import clearance_at, clearance_grid
from .kinematic import KinematicWorld, move
from .oracle_search import (
    HEADING_RAD,
    RASTER_SLACK,
    distance_to_goal,
    primitive_table,
    search,
    turn_steps,
)
from .policies.ranging import wrap
from .robot import KHEPERA3, Robot

RASTER_CM = 1.0  # spacing of the raster of exact static clearances


@dataclass(frozen=True)
class Tier:
    """A lattice of ``cell_cm`` and the clearances a plan on it keeps beyond the robot's radius (cm)."""

    cell_cm: float
    static_margin_cm: float
    mover_margin_cm: float


TIERS = (Tier(2.0, 1.5, 2.0), Tier(1.0, 0.5, 1.0), Tier(0.5, 0.05, 0.3))


class Unsolvable(ArenaError):
    """No plan reaches the goal in time; the message is one line naming the arena and why."""


@dataclass(frozen=True)
class Plan:
    """Wheel speeds from control step ``first_step``: ``wheels`` (n, 2) cm/s (v_r, v_l) and the poses they
    drive ``poses`` (n + 1, 3) cm, rad, with the simulator's arcs; ``tier`` the lattice it was found on."""

    first_step: int
    wheels: np.ndarray
    poses: np.ndarray
    tier: Tier
    expanded: int

    @property
    def end_step(self) -> int:
        return self.first_step + len(self.wheels)

    def times_s(self, dt_s: float) -> np.ndarray:
        return (self.first_step + np.arange(len(self.poses))) * dt_s


@functools.lru_cache(maxsize=64)
def _static_geometry(arena: Arena):
    """The arena's static obstacles as the search takes them, the raster of their exact clearances, and the
    packed world (``sim.raycast.ArenaArrays``) they come from."""
    packed = KinematicWorld([replace(arena, moving=())]).packed
    geometry = (
        packed.circles[0],
        packed.n_circles[0],
        packed.boxes[0],
        packed.n_boxes[0],
        float(arena.width),
        float(arena.height),
    )
    nx, ny = int(arena.width / RASTER_CM) + 1, int(arena.height / RASTER_CM) + 1
    return geometry, clearance_grid(packed, RASTER_CM * np.arange(nx), RASTER_CM * np.arange(ny)), packed


def mover_track(arena: Arena, last_step: int, dt_s: float) -> np.ndarray:
    """Every mover's centre at each control step 0..last_step: (last_step + 1, M, 2) cm."""
    times = np.arange(last_step + 1) * dt_s
    track = np.zeros((last_step + 1, len(arena.moving), 2))
    for m, mover in enumerate(arena.moving):
        track[:, m] = mover.position(times)
    return track


def plan_route(
    arena: Arena,
    pose=None,
    step: int = 0,
    *,
    dt_s: float = 0.1,
    speed_cm_s: float = 15.0,
    turn_speed_cm_s: float = 12.0,
    weight: float = 1.2,
    max_states: int = 2_000_000,
    tiers=TIERS,
    robot: Robot = KHEPERA3,
) -> Plan:
    """A plan from ``pose`` (x, y cm, heading rad; the arena's start when None) at control step ``step`` that
    enters the goal by the arena's last step (``max_time_s`` / ``dt_s``).

    Parameters
    ----------
    speed_cm_s, turn_speed_cm_s : the wheels' speed on straight moves and in turns (at most the robot's top
        speed; below it, the tracking correction has room).
    weight : the heuristic's weight (1: the fastest plan on the lattice; more: found sooner).
    max_states : search states expanded per tier before it gives up on that tier.

    Raises
    ------
    Unsolvable
        When no tier finds a plan.
    """
    x0, y0, th0 = arena.start if pose is None else (float(v) for v in pose)
    if not max(speed_cm_s, turn_speed_cm_s) <= robot.v_max_cm_s:
        raise ValueError(f"the oracle's speeds must be at most the robot's {robot.v_max_cm_s} cm/s")
    last = int(round(arena.max_time_s / dt_s))
    if step >= last:
        raise Unsolvable(f"{arena.source}: unsolvable: no time left (step {step} of {last})")
    geometry, raster, packed = _static_geometry(arena)
    track = mover_track(arena, last, dt_s)
    half_axle = robot.axle_length_cm / 2
    reasons = []
    for tier in tiers:
        table = primitive_table(tier.cell_cm, dt_s, speed_cm_s, turn_speed_cm_s, half_axle)
        start_turns = np.array([turn_steps(wrap(a - th0), dt_s, turn_speed_cm_s, half_axle) for a in HEADING_RAD])
        lattice, heuristic = _lattice(arena, x0, y0, tier, raster, robot, speed_cm_s * dt_s, max_states)
        if not np.isfinite(heuristic).any():
            reasons.append(f"{tier.cell_cm:g} cm: no way on the static map")
            continue
        reach2 = (robot.radius_cm + tier.mover_margin_cm + np.array([m.r for m in arena.moving])) ** 2
        found = search(
            (x0, y0, th0, step, last),
            lattice,
            heuristic,
            raster,
            RASTER_CM,
            geometry,
            robot.radius_cm + tier.static_margin_cm,
            track,
            reach2.reshape(-1),
            np.array(arena.goal, dtype=np.float64),
            table[:5],
            start_turns[:, 0].astype(np.int64),
            weight,
        )
        head_before, codes, departures, used, expanded = found
        if len(codes) == 0:
            searched = f"{expanded} states" if expanded >= 0 else f"gave up after {-expanded} states"
            reasons.append(f"{tier.cell_cm:g} cm: no plan in time ({searched})")
            continue
        wheels = _wheels(head_before, codes, departures, used, step, table[5], start_turns[:, 1])
        poses = _poses(x0, y0, th0, wheels, dt_s, robot.axle_length_cm)
        if _clear(arena, packed, poses, step, track, robot):
            return Plan(step, wheels, poses, tier, int(expanded))
        reasons.append(f"{tier.cell_cm:g} cm: the driven plan touches an obstacle")
    why = "; ".join(reasons)
    raise Unsolvable(f"{arena.source}: unsolvable: no plan reaches the goal by {last * dt_s:g} s ({why})")


def _lattice(arena, x0, y0, tier, raster, robot, step_cm, max_states):
    """The lattice through (x0, y0) of the tier's spacing, and the heuristic on it: the 8-connected way's length
    to the goal (cm) over points that may be free (optimistic, so that it prunes no plan)."""
    h = tier.cell_cm
    ox, oy = x0 - math.floor(x0 / h) * h, y0 - math.floor(y0 / h) * h
    nx, ny = int((arena.width - ox) / h) + 1, int((arena.height - oy) / h) + 1
    xs, ys = ox + h * np.arange(nx), oy + h * np.arange(ny)
    near = raster[np.clip(np.rint(xs / RASTER_CM).astype(int), 0, raster.shape[0] - 1)][
        :, np.clip(np.rint(ys / RASTER_CM).astype(int), 0, raster.shape[1] - 1)
    ]
    free = near >= robot.radius_cm + tier.static_margin_cm - RASTER_SLACK * RASTER_CM - 0.5 * h
    gx, gy, gr = arena.goal
    in_goal = free & (np.hypot(xs[:, None] - gx, ys[None, :] - gy) <= gr)
    heuristic = distance_to_goal(free, h, np.argwhere(in_goal).astype(np.int64))
    return (ox, oy, h, float(nx), float(ny), step_cm, float(max_states)), heuristic


def _wheels(head_before, codes, departures, used, step, table_wheels, start_wheels) -> np.ndarray:
    """The plan's wheel speeds (n, 2) cm/s, step by step: waits (still) before each move's departure."""
    rows, t = [], step
    for k, code, departure, n in zip(head_before, codes, departures, used):
        rows += [(0.0, 0.0)] * int(departure - t)
        wheel = table_wheels[k, code] if code >= 0 else (start_wheels[-1 - code], -start_wheels[-1 - code])
        rows += [tuple(wheel)] * int(n)
        t = departure + n
    return np.array(rows, dtype=np.float64).reshape(-1, 2)


@njit(cache=True, error_model="numpy")
def _poses(x0, y0, th0, wheels, dt, axle):
    """The poses (n + 1, 3) the wheel speeds (n, 2) drive from (x0, y0, th0), by the simulator's arcs."""
    state = np.empty((1, 3))
    state[0, 0], state[0, 1], state[0, 2] = x0, y0, th0
    out = np.empty((wheels.shape[0] + 1, 3))
    out[0] = state[0]
    for k in range(wheels.shape[0]):
        move(state, 0, wheels[k, 0], wheels[k, 1], dt, axle)
        out[k + 1] = state[0]
    return out


def _clear(arena: Arena, packed, poses, step: int, track, robot: Robot) -> bool:
    """Whether the robot at each pose keeps clear of the static map (``packed``: its arrays, from
    :func:`_static_geometry`) and of each mover at that step."""
    if (clearance_at(packed, poses[1:, 0].copy(), poses[1:, 1].copy()) < robot.radius_cm).any():
        return False
    if not arena.moving:
        return True
    steps = np.minimum(step + np.arange(len(poses)), len(track) - 1)
    centres = track[steps]  # (n + 1, M, 2)
    gaps = np.hypot(poses[:, None, 0] - centres[..., 0], poses[:, None, 1] - centres[..., 1])
    return bool((gaps[1:] >= robot.radius_cm + np.array([m.r for m in arena.moving])).all())


class OraclePolicy:
    """Drives :func:`plan_route`'s plan in ``env``: needs the pose in the observation, no sensing.

    Each step it drives the plan's wheel speeds for that step, corrected toward the planned pose (a
    tracking law: speed by the error along the heading, turn by the heading error and the sideways error).
    It plans again from the measured pose when that lies more than ``replan_cm`` or ``replan_deg`` from the
    plan, or when the plan has run out.  When no plan exists it gives up (outcome ``gave_up``) and says why
    in ``reason``.

    Parameters
    ----------
    env : Arena
    dt_s : float, the control step (s) the plan is made for.
    """

    def __init__(
        self,
        env: Arena,
        dt_s: float = 0.1,
        *,
        replan_cm: float = 1.0,
        replan_deg: float = 5.0,
        gains=(1.0, 2.0, 0.02),
        robot: Robot = KHEPERA3,
    ):
        if not (math.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f"dt_s must be > 0, got {dt_s!r}")
        if not (replan_cm > 0 and replan_deg > 0):
            raise ValueError(f"replan_cm and replan_deg must be > 0, got {replan_cm!r}, {replan_deg!r}")
        self.env, self.dt_s, self.robot = env, float(dt_s), robot
        self.replan_cm, self.replan_rad = float(replan_cm), math.radians(replan_deg)
        self.gains = tuple(float(g) for g in gains)
        self.wheel_limits_cm_s = (-robot.v_max_cm_s, robot.v_max_cm_s)
        self.reset(1)

    def reset(self, n_robots: int) -> None:
        if n_robots != 1:
            raise ValueError("the oracle drives one robot in its own arena")
        self.step, self.plan, self.plans, self.reason = 0, None, 0, ""

    def _off_plan(self, pose) -> bool:
        plan, k = self.plan, self.step - self.plan.first_step
        if k >= len(plan.wheels):
            return True
        ref = plan.poses[k]
        return (
            math.hypot(pose[0] - ref[0], pose[1] - ref[1]) > self.replan_cm
            or abs(wrap(pose[2] - ref[2])) > self.replan_rad
        )

    def _command(self, pose):
        """The plan's wheel speeds at this step with the tracking correction (cm/s)."""
        k = self.step - self.plan.first_step
        (v_r, v_l), ref = self.plan.wheels[k], self.plan.poses[k]
        half_axle = self.robot.axle_length_cm / 2
        v, w = (v_r + v_l) / 2, (v_r - v_l) / (2 * half_axle)
        dx, dy = pose[0] - ref[0], pose[1] - ref[1]
        along = math.cos(ref[2]) * dx + math.sin(ref[2]) * dy
        aside = -math.sin(ref[2]) * dx + math.cos(ref[2]) * dy
        k_along, k_heading, k_aside = self.gains
        v -= k_along * along
        w -= k_heading * wrap(pose[2] - ref[2]) + k_aside * v * aside
        return v + w * half_axle, v - w * half_axle

    def __call__(self, obs):
        pose = tuple(float(np.asarray(obs[key]).reshape(-1)[0]) for key in ("x_cm", "y_cm", "heading_rad"))
        try:
            if self.plan is None or self._off_plan(pose):
                self.plan = plan_route(self.env, pose, self.step, dt_s=self.dt_s, robot=self.robot)
                self.plans += 1
        except Unsolvable as error:
            self.reason = str(error)
            return np.zeros(1), np.zeros(1), np.ones(1, dtype=bool)
        v_r, v_l = self._command(pose)
        self.step += 1
        return np.array([v_r]), np.array([v_l])
