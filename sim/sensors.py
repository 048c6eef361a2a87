"""The Khepera III's sensors as cones of rays, and the d_f, d_l, d_r the controller reads.

A sensor sits on the robot's rim at its heading and reports the nearest echo
over its cone of rays, measured from the rim; beyond its range it reports its
maximum range.  The controller's inputs come from one of three models:

``groups`` (default; the paper's front / left / right *groups* of sensors)
    d_f = nearest of ultrasonic 0 deg and infrared +-13.3 deg; d_l = nearest of
    ultrasonic +46.1 and infrared +42.8, +76.7; d_r the mirror.  Ultrasonic
    cones +-15 deg, infrared +-7.5 deg.  Goal-aware reading on.
``narrow``
    Three narrow ultrasonic cones (+-7.5 deg) at 0, +46.1 and -46.2 deg, no
    groups.  Goal-aware reading on.
``paper_literal``
    ``narrow`` without the goal-aware reading (kept so its failure can be shown).

Goal-aware reading: a ray within ``goal_angle_deg`` of the goal's bearing (by
default the ultrasonic cone's half width plus 15 degrees) whose
echo lies at or beyond the goal (from the robot's centre, less the goal's
radius) reads as no echo, so a goal next to a wall does not look like an
obstacle.  Measured in this project: without it a goal near a wall made the
robot loop for ever.

Every reading of the controller's inputs is clipped to 20..150 cm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np
from numba import njit

from .bvh import arena_tree, boxes_in_sector, listed_boxes
from .cones import cone_nearest, nearest_first
from .raycast import cast_subset, in_cone
from .robot import KHEPERA3, Robot

D_MIN_CM, D_MAX_CM = 20.0, 150.0
_GROUPS = {  # sensor name -> 0 front, 1 left, 2 right
    "us_front": 0,
    "ir_front_left_center": 0,
    "ir_front_right_center": 0,
    "us_front_left": 1,
    "ir_front_left": 1,
    "ir_left": 1,
    "us_front_right": 2,
    "ir_front_right": 2,
    "ir_right": 2,
}
_NARROW = {"us_front": 0, "us_front_left": 1, "us_front_right": 2}


class SensorArrays(NamedTuple):
    """A sensor model as the kernels take it (S sensors, up to K rays each).

    origin_dir : (S, 2) sensor directions in the robot frame; ray_dir : (S, K, 2) ray directions;
    n_rays : (S,) rays used per sensor; cone : (S, 2) cos and sin of each cone's half angle;
    min_range, max_range : (S,) cm; group : (S,) 0 front, 1 left, 2 right, -1 none;
    goal_aware : read echoes at or beyond the goal, near its bearing, as far; cos_goal_angle : that angle's cosine.
    exact : sense by exact cones (``sim.cones``), else by the ray fan; edges : (S, 2, 2) unit directions of each
    cone's edges (offsets -half, +half angle) in the robot frame; sin_goal_angle : the goal-aware angle's sine;
    cos_goal_meet : (S,) cosine of each cone's half angle plus the goal-aware angle (the goal's part meets a cone
    when the goal lies within that angle of its axis).
    """

    origin_dir: np.ndarray
    ray_dir: np.ndarray
    n_rays: np.ndarray
    cone: np.ndarray
    min_range: np.ndarray
    max_range: np.ndarray
    group: np.ndarray
    goal_aware: bool
    cos_goal_angle: float
    exact: bool
    edges: np.ndarray
    sin_goal_angle: float
    cos_goal_meet: np.ndarray


@dataclass(frozen=True)
class SensorModel:
    """Arrays that drive the sensing kernel (see the module docstring).

    ``ray_offsets`` (S, K) rad per sensor (NaN pads sensors with fewer rays);
    ``group`` (S,) 0/1/2 for front/left/right or -1; ``noise_sd_cm`` Gaussian
    ultrasonic range noise (0: none); ``dropout`` probability an ultrasonic echo is lost.
    Derived for the kernel: ``origin_dir`` (S, 2) cos, sin of each heading,
    ``ray_dir`` (S, K, 2) of heading + offset, ``n_rays`` (S,).
    """

    name: str
    headings: np.ndarray
    min_range: np.ndarray
    max_range: np.ndarray
    ray_offsets: np.ndarray
    group: np.ndarray
    goal_aware: bool
    goal_angle_rad: float
    noise_sd_cm: float = 0.0
    dropout: float = 0.0
    sensing: str = "cones"

    @cached_property
    def arrays(self) -> SensorArrays:
        """The model as the kernels take it."""
        return SensorArrays(
            self.origin_dir,
            self.ray_dir,
            self.n_rays,
            self.cone,
            self.min_range,
            self.max_range,
            self.group,
            bool(self.goal_aware),
            math.cos(self.goal_angle_rad),
            self.sensing == "cones",
            np.stack(
                [
                    np.column_stack(
                        [np.cos(self.headings + sign * self.half), np.sin(self.headings + sign * self.half)]
                    )
                    for sign in (-1.0, 1.0)
                ],
                axis=1,
            ),
            math.sin(self.goal_angle_rad),
            np.cos(self.half + self.goal_angle_rad),
        )

    @cached_property
    def half(self) -> np.ndarray:
        """(S,) each sensor's cone half angle (rad): its widest ray."""
        return np.nanmax(np.abs(self.ray_offsets), axis=1)

    @cached_property
    def origin_dir(self) -> np.ndarray:
        return np.column_stack([np.cos(self.headings), np.sin(self.headings)])

    @cached_property
    def ray_dir(self) -> np.ndarray:
        total = np.nan_to_num(self.headings[:, None] + self.ray_offsets)
        return np.stack([np.cos(total), np.sin(total)], axis=-1)

    @cached_property
    def n_rays(self) -> np.ndarray:
        return (~np.isnan(self.ray_offsets)).sum(axis=1).astype(np.int64)

    @cached_property
    def cone(self) -> np.ndarray:
        """(S, 2) cos and sin of each sensor's cone half angle (its widest ray)."""
        return np.column_stack([np.cos(self.half), np.sin(self.half)])

    @cached_property
    def ray_valid(self) -> np.ndarray:
        """(S, K) bool, the real rays (not padding)."""
        return ~np.isnan(self.ray_offsets)

    def draw_noise(self, rng: np.random.Generator | None, n_robots: int) -> np.ndarray:
        """Per-sensor echo offsets (B, S) cm for one step: Gaussian noise, NaN for a lost echo.

        Only the ultrasonic sensors (those with a minimum range) are noisy;
        zeros when ``rng`` is None or the model is noiseless.
        """
        noise = np.zeros((n_robots, self.headings.shape[0]))
        if rng is not None and (self.noise_sd_cm > 0 or self.dropout > 0):
            ultrasonic = (self.min_range > 0)[None, :]
            if self.noise_sd_cm > 0:
                noise = np.where(ultrasonic, rng.normal(0.0, self.noise_sd_cm, noise.shape), 0.0)
            if self.dropout > 0:
                drop = (rng.random(noise.shape) < self.dropout) & ultrasonic
                noise = np.where(drop, np.nan, noise)
        return noise


SENSOR_MODELS = ("groups", "narrow", "paper_literal")
SENSINGS = ("cones", "rays")  # exact cones (sim.cones; the default), or the fan of rays in each cone


def sensor_model(
    name: str = "groups",
    robot: Robot = KHEPERA3,
    *,
    rays_us: int = 5,
    rays_ir: int = 3,
    goal_angle_deg: float | None = None,
    noise_sd_cm: float = 0.0,
    dropout: float = 0.0,
    sensing: str = "cones",
) -> SensorModel:
    """Build one of the sensor models ``groups``, ``narrow`` or ``paper_literal``.

    ``goal_angle_deg`` defaults to the ultrasonic cone's half width plus 15
    degrees (30 for ``groups``, 22.5 for ``narrow``): measured on 12 random
    250 x 250 arenas with three circles and the goal in a corner, the untuned
    navigator reached 0 / 3 / 9 of 12 with 10 / 20 / 30 degrees (``groups``)
    and 2 / 10 / 10 (``narrow``); a tolerance narrower than the cone leaves its
    edge rays reading the walls beside the goal as obstacles.

    ``sensing``: ``cones`` (default) reads the nearest reflector in the whole cone
    (``sim.cones``: exact, no gaps between rays); ``rays`` the nearest echo of each
    sensor's fan of rays (``rays_us``, ``rays_ir`` per cone), as PyBullet casts them
    (the PyBullet backend always casts the fan, whatever this says).
    """
    if sensing not in SENSINGS:
        raise ValueError(f"sensing must be one of {', '.join(SENSINGS)}, got {sensing!r}")
    if name not in SENSOR_MODELS:
        raise ValueError(f"sensor model must be one of {', '.join(SENSOR_MODELS)}, got {name!r}")
    us_half_deg = 15.0 if name == "groups" else 7.5
    us_half = math.radians(us_half_deg)
    if goal_angle_deg is None:
        goal_angle_deg = us_half_deg + 15.0
    ir_half = math.radians(7.5)
    n_us = rays_us if name == "groups" else 3
    width = max(n_us, rays_ir)
    offsets = np.full((len(robot.sensors), width), np.nan)
    group = np.full(len(robot.sensors), -1, dtype=np.int64)
    table = _GROUPS if name == "groups" else _NARROW
    for i, s in enumerate(robot.sensors):
        n, half = (n_us, us_half) if s.kind == "ultrasonic" else (rays_ir, ir_half)
        offsets[i, :n] = np.linspace(-half, half, n) if n > 1 else 0.0
        group[i] = table.get(s.name, -1)
    return SensorModel(
        name=name,
        headings=robot.sensor_headings_rad(),
        min_range=np.array([s.min_range_cm for s in robot.sensors]),
        max_range=np.array([s.max_range_cm for s in robot.sensors]),
        ray_offsets=offsets,
        group=group,
        goal_aware=name != "paper_literal",
        goal_angle_rad=math.radians(goal_angle_deg),
        noise_sd_cm=noise_sd_cm,
        dropout=dropout,
        sensing=sensing,
    )


@njit(cache=True, error_model="numpy")
def _goal_masked(t, dx, dy, gux, guy, goal_dist, goal_r, radius, goal_aware, cos_goal_angle):
    """The goal-aware reading of one ray: an echo toward the goal from at or beyond it is no echo."""
    if goal_aware and dx * gux + dy * guy >= cos_goal_angle and t + radius >= goal_dist - goal_r:
        return math.inf
    return t


@njit(cache=True, error_model="numpy")
def _reading(nearest, noise, min_range, max_range):
    """A sensor's range and its input to its group (inf: none) from its nearest echo (cm), with its noise (NaN:
    a dropped echo) and range limits."""
    if math.isnan(noise):
        nearest = math.inf
    elif nearest < math.inf:
        nearest = max(nearest + noise, 0.0)
    if nearest <= max_range:
        return max(nearest, min_range), max(nearest, min_range)
    return max_range, math.inf


@njit(cache=True, inline="always", error_model="numpy")
def _record(s, nearest, noise, min_range, max_range, group, ranges, d):
    """Sensor ``s``'s reading from its nearest echo: noise or dropout, range limits, its group's input."""
    ranges[s], contribution = _reading(nearest, noise[s], min_range[s], max_range[s])
    g = group[s]
    if g >= 0:
        d[g] = min(d[g], contribution)


@njit(cache=True, error_model="numpy")
def _goal_direction(x, y, goal_x, goal_y):
    goal_dist = math.sqrt((goal_x - x) ** 2 + (goal_y - y) ** 2)
    gux = (goal_x - x) / goal_dist if goal_dist > 0 else 1.0
    guy = (goal_y - y) / goal_dist if goal_dist > 0 else 0.0
    return goal_dist, gux, guy


@njit(cache=True, inline="always", error_model="numpy")
def _clip_inputs(d):
    for j in range(3):
        d[j] = min(max(d[j], D_MIN_CM), D_MAX_CM)


@njit(cache=True, inline="always", error_model="numpy")
def _bound(s, max_range, noise, inputs_only):
    """Beyond this distance (cm) sensor s's nearest echo is not used: its range, or the inputs' largest value,
    less its noise."""
    return (min(max_range[s], D_MAX_CM) if inputs_only else max_range[s]) - noise[s]


class Scratch(NamedTuple):
    """Working space of :func:`sense` for arenas of up to C circles and X boxes: ``circle_idx`` (C,) and
    ``box_idx`` (X,) int64, the obstacles in a ray fan's cone; ``order`` (C + X,) int64 and ``keys`` (C + X,),
    the exact cones' nearest-first list (circles, and the boxes of an arena without a hierarchy)."""

    circle_idx: np.ndarray
    box_idx: np.ndarray
    order: np.ndarray
    keys: np.ndarray


@njit(cache=True, error_model="numpy")
def scratch_for(world):
    """:class:`Scratch` for the arenas of ``world`` (``sim.raycast.ArenaArrays``)."""
    C, X = world.circles.shape[1], world.boxes.shape[1]
    return Scratch(
        np.empty(C, dtype=np.int64), np.empty(X, dtype=np.int64), np.empty(C + X, dtype=np.int64), np.empty(C + X)
    )


@njit(cache=True, inline="always", error_model="numpy")
def _cone_reading(ox, oy, e1x, e1y, e2x, e2y, toward_goal, goal, bound, slack, circles, n_circles, boxes, near, w, h):
    """Nearest reflector in the cone between the unit edge directions e1 (clockwise) and e2; any value above
    ``bound`` when none is within it.

    ``goal`` = (threshold, gmx, gmy, gpx, gpy): goal-aware reading when threshold < inf.  Inside the part of
    the cone within the goal angle of the goal's direction (edges gm and gp, that direction turned clockwise
    and counter-clockwise by the goal angle), a reflector at or beyond ``threshold`` is no echo;
    ``toward_goal``: whether that part meets the cone.  So the whole cone's nearest reflector is the reading
    when it is nearer than the threshold; otherwise the reading is the nearest on the cone's sides outside
    the goal's part.  ``near`` = (order, keys, n): the obstacles by ``sim.cones.nearest_first`` from a point
    ``slack`` from the apex; ``boxes`` = (boxes, tree): the arena's boxes and their hierarchy
    (``sim.bvh.arena_tree``), searched through it when they have one (else they are listed).
    """
    order, keys, n = near
    boxes, tree = boxes
    threshold, gmx, gmy, gpx, gpy = goal
    reading = math.inf
    for part in range(3):  # the whole cone, then its clockwise and counter-clockwise sides outside the goal's part
        u1x, u1y, u2x, u2y = e1x, e1y, e2x, e2y
        if part == 1:
            if e1x * gmy - e1y * gmx <= 0.0:  # gm is not counter-clockwise of e1: no clockwise side
                continue
            u2x, u2y = gmx, gmy
        elif part == 2:
            if gpx * e2y - gpy * e2x <= 0.0:
                continue
            u1x, u1y = gpx, gpy
        nearest = cone_nearest(
            ox, oy, u1x, u1y, u2x, u2y, bound, slack, circles, n_circles, boxes, order, keys, n, w, h
        )
        nearest = boxes_in_sector(tree, ox, oy, u1x, u1y, u2x, u2y, nearest, bound, boxes)
        if part > 0:
            reading = min(reading, nearest)
        elif nearest < threshold or nearest > bound or not toward_goal:
            return nearest
    return reading


@njit(cache=True, error_model="numpy")
def _goal_cone(aware, cos_goal, sin_goal, goal_dist, gux, guy, goal_r, radius):
    """The goal-aware part of the exact cones, once per robot: the goal's clearance and its direction turned
    by -/+ the goal angle; infinitely far when the cones do not know the goal (scalars only)."""
    if not aware:
        return (math.inf, 0.0, 0.0, 0.0, 0.0)
    cg, sg = cos_goal, sin_goal
    return (
        goal_dist - goal_r - radius,
        gux * cg + guy * sg,
        -gux * sg + guy * cg,
        gux * cg - guy * sg,
        gux * sg + guy * cg,
    )


@njit(cache=True, error_model="numpy")
def sense(x, y, heading, a, radius, sensors, world, noise, ranges, d, scratch, inputs_only):
    """Readings of one robot in arena ``a``: ``ranges`` (S,) per sensor and ``d`` (3,) = d_f, d_l, d_r (clipped).

    ``sensors``: :class:`SensorArrays`; ``world``: ``sim.raycast.ArenaArrays``; ``noise`` (S,) is added to
    each sensor's echo (cm; NaN marks a dropped echo); ``scratch``: :class:`Scratch` for this world.  With
    ``inputs_only`` the exact cones read only the grouped sensors, to the inputs' 150 cm (the others'
    ``ranges`` NaN).  How the cones and the fan are searched: docs/simulation.md.  It calls no helper
    that takes arrays unless numba inlines it: a call would count the arrays' references (docs/speed.md).
    """
    g = world.box_row[a]
    circles, n_circles, boxes, n_boxes = world.circles[a], world.n_circles[a], world.boxes[g], world.n_boxes[g]
    tree = arena_tree(world.tree, g)
    searched = (boxes, tree)
    w, h = world.sizes[a, 0], world.sizes[a, 1]
    goal_x, goal_y, goal_r = world.goals[a, 0], world.goals[a, 1], world.goals[a, 2]
    origin_dir, ray_dir, cone, max_range = sensors.origin_dir, sensors.ray_dir, sensors.cone, sensors.max_range
    circle_idx, box_idx = scratch.circle_idx, scratch.box_idx
    goal_aware, cos_goal = sensors.goal_aware, sensors.cos_goal_angle
    ch = math.cos(heading)
    sh = math.sin(heading)
    goal_dist, gux, guy = _goal_direction(x, y, goal_x, goal_y)
    aware = sensors.exact and goal_aware
    goal = _goal_cone(aware, cos_goal, sensors.sin_goal_angle, goal_dist, gux, guy, goal_r, radius)
    for j in range(3):
        d[j] = math.inf
    order, keys, n_near = scratch.order, scratch.keys, 0
    if sensors.exact:
        reach = 0.0
        for s in range(origin_dir.shape[0]):
            if not (inputs_only and sensors.group[s] < 0) and not math.isnan(noise[s]):
                reach = max(reach, _bound(s, max_range, noise, inputs_only))
        listed = listed_boxes(tree, n_boxes)  # a few boxes join the circles' list; more, their hierarchy
        n_near = nearest_first(x, y, reach + radius, circles, n_circles, boxes, listed, order, keys)
    for s in range(origin_dir.shape[0]):
        if sensors.exact and inputs_only and sensors.group[s] < 0:
            ranges[s] = math.nan
            continue
        ax = ch * origin_dir[s, 0] - sh * origin_dir[s, 1]
        ay = sh * origin_dir[s, 0] + ch * origin_dir[s, 1]
        ox = x + radius * ax
        oy = y + radius * ay
        if sensors.exact:
            nearest = math.inf
            if not math.isnan(noise[s]):
                bound = _bound(s, max_range, noise, inputs_only)
                e = sensors.edges[s]
                e1x, e1y = ch * e[0, 0] - sh * e[0, 1], sh * e[0, 0] + ch * e[0, 1]
                e2x, e2y = ch * e[1, 0] - sh * e[1, 1], sh * e[1, 0] + ch * e[1, 1]
                toward = ax * gux + ay * guy > sensors.cos_goal_meet[s]
                near = (order, keys, n_near)
                nearest = _cone_reading(
                    ox, oy, e1x, e1y, e2x, e2y, toward, goal, bound, radius, circles, n_circles, searched, near, w, h
                )
            _record(s, nearest, noise, sensors.min_range, max_range, sensors.group, ranges, d)
            continue
        n_ci, n_bi = in_cone(
            ox,
            oy,
            ax,
            ay,
            cone[s, 0],
            cone[s, 1],
            max_range[s],
            circles,
            n_circles,
            boxes,
            n_boxes,
            circle_idx,
            box_idx,
        )
        nearest = math.inf
        for k in range(sensors.n_rays[s]):
            dx = ch * ray_dir[s, k, 0] - sh * ray_dir[s, k, 1]
            dy = sh * ray_dir[s, k, 0] + ch * ray_dir[s, k, 1]
            t = cast_subset(ox, oy, dx, dy, circles, circle_idx, n_ci, boxes, box_idx, n_bi, w, h)
            masked = _goal_masked(t, dx, dy, gux, guy, goal_dist, goal_r, radius, goal_aware, cos_goal)
            nearest = min(nearest, masked)
        _record(s, nearest, noise, sensors.min_range, max_range, sensors.group, ranges, d)
    _clip_inputs(d)


def observation(state: np.ndarray, goals: np.ndarray, d: np.ndarray, ranges: np.ndarray) -> dict:
    """The observation dict of B robots from poses (B, 3), goals (B, 3), inputs (B, 3), ranges (B, S).

    (B,) arrays ``d_f``, ``d_l``, ``d_r`` (cm), ``goal_bearing_rad`` (robot
    frame, positive to the left), ``goal_distance_cm``, the pose ``x_cm``,
    ``y_cm``, ``heading_rad`` (for policies that know the map, like the expert;
    the fuzzy navigator ignores it) and ``ranges`` (B, S) cm.
    """
    dx, dy = goals[:, 0] - state[:, 0], goals[:, 1] - state[:, 1]
    bearing = (np.arctan2(dy, dx) - state[:, 2] + np.pi) % (2 * np.pi) - np.pi
    return {
        "d_f": d[:, 0],
        "d_l": d[:, 1],
        "d_r": d[:, 2],
        "goal_bearing_rad": bearing,
        "goal_distance_cm": np.sqrt(dx * dx + dy * dy),  # as sim.closed_loop computes it, to the last bit
        "ranges": ranges,
        "x_cm": state[:, 0].copy(),
        "y_cm": state[:, 1].copy(),
        "heading_rad": state[:, 2].copy(),
    }


@njit(cache=True, error_model="numpy")
def sense_from_rays(
    x,
    y,
    goal_x,
    goal_y,
    goal_r,
    radius,
    ray_t,
    ray_dirs,
    n_rays,
    min_range,
    max_range,
    group,
    goal_aware,
    cos_goal_angle,
    noise,
    ranges,
    d,
):
    """Readings from per-ray echo distances cast elsewhere (the PyBullet backend's rays).

    ``ray_t`` (S, K) cm from each sensor's rim origin, inf for no echo;
    ``ray_dirs`` (S, K, 2) world-frame unit directions.  The same rules as
    :func:`sense`: goal-aware reading, noise and dropouts, range limits, groups.
    """
    goal_dist, gux, guy = _goal_direction(x, y, goal_x, goal_y)
    for j in range(3):
        d[j] = math.inf
    for s in range(ray_t.shape[0]):
        nearest = math.inf
        for k in range(n_rays[s]):
            nearest = min(
                nearest,
                _goal_masked(
                    ray_t[s, k],
                    ray_dirs[s, k, 0],
                    ray_dirs[s, k, 1],
                    gux,
                    guy,
                    goal_dist,
                    goal_r,
                    radius,
                    goal_aware,
                    cos_goal_angle,
                ),
            )
        _record(s, nearest, noise, min_range, max_range, group, ranges, d)
    _clip_inputs(d)
