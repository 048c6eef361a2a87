"""The fusion navigator: three behaviours (goal seeking, obstacle avoidance, boundary following) fused by a
fuzzy system's weights, with a small memory per robot.  Every number of it is one tunable vector.

Each step (of ``DT_S``) the robot reads its 14 ranges, watches for movers and guards its command; every
``decide_every`` steps (and at once when a mover begins an evasion, and every step while one lasts) it
decides, and holds that decision's command until the next.  The watches, the mode's clock and the map count
decisions; their thresholds are in seconds.  A decision:

- **maps** them (:mod:`sim.policies.mapping`): while the goal is out of sight on the map it builds, the
  farthest cell of its shortest known way that it can see in straight line stands in for the goal (its
  bearing, and the way's length for the goal distance) in everything below; ``inflate_cm`` the margin it
  keeps off mapped obstacles, ``forget_s`` how long what only the ultrasonic sensors saw stays mapped once a
  mover has been seen (a mover's track would stand as a wall);
- **scans** ``DIRECTIONS`` headings around the goal's bearing, each free as far as the robot's swept
  corridor (radius plus ``margin_cm``) is clear of echo points, at most ``look_cm``.  Goal seeking heads
  straight for the goal when its corridor is free, else for the free point O of least
  |xO| + |O goal| (TangentBug's heuristic) plus ``turn_cost_cm`` per rad away from the direction it chose
  last step (without it the robot flip-flops between two gaps).  Avoidance heads for the longest corridor
  away from the nearest echo.
  Boundary following is ``sim.policies.ranging.follow`` on the followed side at ``want_cm``;
- **switches mode** (the memory): it starts following a boundary in a local minimum (the heuristic
  distance has grown for ``worse_s``, or the goal has come no nearer for ``stall_s``; both counted afresh
  after an evasion: a robot pushed back by a mover is not held by the arena), on the side that turns toward
  the goal; it leaves when, after ``min_follow_s``, the free corridor toward the goal ends
  nearer to it than the least goal distance seen while following, by ``leave_margin_cm`` (TangentBug's
  condition), or reaches the goal.  It follows the other way when it comes back where following began
  (within ``home_cm``), when it turns a full circle within ``circle_cm`` (round a wall's end its cones
  miss) and when following has brought the goal no nearer for ten times ``stall_s``.  It never gives up;
- **evades** moving obstacles (:func:`sim.policies.motion.mover_echo`: an infrared echo inside space the
  last steps' readings saw empty), each remembered where it was seen last (up to :data:`MOVERS`; a sighting
  within :data:`SAME_MOVER_CM` of one is that one moved on) for ``evade_s`` after: full speed toward the
  free heading nearest the goal's that keeps ``dodge_cm`` clear of every remembered mover over the next
  :data:`PREDICT_S` (:func:`mover_clearance`: each taken as coming straight at the robot, as large and as fast
  as the largest and fastest the robot is built for; else the free heading that keeps clearest), kept while
  it stays free and that clear, backing out along it when
  it lies behind (turning round to it instead when an echo within ``margin_cm`` or a mapped obstacle lies
  right behind: :func:`blocked_behind`), seeking and following set aside.  Remembering one mover only, it
  fled one into another;
- **guards** its command (not while evading): wheels that, held for ``GUARD_STEPS``, would bring its body
  within ``GUARD_CM`` of an infrared echo of the last LAG steps (:func:`sim.policies.motion.runs_into_echo`)
  turn it in place instead.  Turning fast past a wall's end that one narrow cone saw, the next step's cones
  miss it and the scan heads into it; a round robot turning in place hits nothing, and its cones sweep the
  gap;
- **fuses**: a zero-order Sugeno system (:func:`fusion_system`) reads the nearest echo, how far off the
  goal the best free heading lies and the mode and gives
  each behaviour a weight and the speed (a share of the top speed).  Seeking and avoidance fuse as
  directions (the weighted mean), the result with following as wheel commands (the weighted mean), on
  the robot's full wheel range (turning in place allowed; ``gain_per_rad`` the turn per rad of error).

``theta`` is the fuzzy system's parameters (bells, then each rule's four constants) followed by the
crisp ones (:data:`CRISP`); :func:`fusion_layout` gives every name and bound.
"""

from __future__ import annotations

import copy
import math
from typing import NamedTuple

import numpy as np
from numba import njit

from fuzzy.system import Compiled, Variable, from_rules, infer_row, scratch_size

from ..observation import GOAL_BEARING, GOAL_DISTANCE, HEADING, RANGES, X, Y
from .mapping import CELL_CM, CELLS, MapRays, map_frame, map_rays, map_size, map_waypoint, occupied_along, start_map
from .motion import HEAD, LAG, Cones, infrared_cones, mover_echo, runs_into_echo, take_snapshot
from .ranging import (
    CompiledStepPolicy,
    Ranging,
    follow,
    free_distance,
    goal_position,
    khepera_ranging,
    nearest_echo,
    nearest_on_side,
    seen_free,
    steer,
    steer_either_way,
    wrap,
)

DIRECTIONS = 36
DODGE_CM = 20.0  # how free (cm, or as far as the goal) a heading evasion takes must be
BACK_CLEAR_CM = 8.5  # how far behind its back (cm) the map must hold nothing for the robot to back out
MOVERS = 3  # moving obstacles remembered at once
SAME_MOVER_CM = 15.0  # a mover seen within this of a remembered one is that one, moved on
DT_S = 0.1  # the closed loop's step (s): the thresholds in seconds count steps of it
MOVER_RADIUS_CM = 10.0  # a mover's assumed radius: the largest of the benchmark's
MOVER_SPEED_CM_S = 8.0  # a mover's assumed speed, straight at the robot: the fastest of the benchmark's
PREDICT_S = 1.5  # how far ahead evasion predicts
GUARD_STEPS = 3  # how many steps ahead the guard looks
GUARD_CM = 0.5  # the clearance (cm) the guard keeps from the infrared echoes of the last LAG steps
GUARD_SPIN = 0.25  # the least turn in place (share of the top wheel speed) when the guard stops the robot

#: The crisp parameters: name, hand-set value, lower and upper bound.
CRISP = (
    ("look_cm", 60.0, 30.0, 120.0),
    ("margin_cm", 3.0, 1.0, 8.0),
    ("turn_cost_cm", 5.0, 0.0, 30.0),
    ("worse_s", 0.5, 0.2, 3.0),
    ("stall_s", 3.0, 1.0, 15.0),
    ("min_follow_s", 3.0, 0.5, 10.0),
    ("leave_margin_cm", 10.0, 2.0, 30.0),
    ("want_cm", 7.0, 4.0, 15.0),
    ("lost_cm", 17.0, 10.0, 30.0),
    ("home_cm", 8.0, 4.0, 15.0),
    ("gain_per_rad", 2.5, 1.0, 5.0),
    ("circle_cm", 35.0, 15.0, 60.0),
    ("evade_s", 1.0, 0.0, 1.5),
    ("dodge_cm", 1.0, 0.0, 10.0),
    ("inflate_cm", 5.0, 2.5, 10.0),
    ("forget_s", 10.0, 1.0, 30.0),
)
(
    LOOK,
    MARGIN,
    TURN_COST,
    WORSE_S,
    STALL_S,
    MIN_FOLLOW_S,
    LEAVE,
    WANT,
    LOST,
    HOME,
    GAIN,
    CIRCLE,
    EVADE,
    DODGE,
    INFLATE,
    FORGET,
) = range(len(CRISP))

#: A robot's named memory, the head of its memory row (the fuzzy system's inputs, outputs and scratch, the
#: guard's poses, the last LAG steps' snapshots (sim.policies.motion) and the map follow it).
STATE = np.dtype(
    [
        ("mode", "f8"),  # SEEKING or FOLLOWING
        ("side", "f8"),  # the side (+1 left) the followed boundary is on
        ("d_followed", "f8"),  # the least goal distance (cm) seen while following
        ("follow_x", "f8"),  # where following began (cm)
        ("follow_y", "f8"),
        ("away", "f8"),  # 1 once following has gone 3 home_cm from there
        ("steps", "f8"),  # steps in the present mode
        ("last_dir", "f8"),  # the world direction (rad) the scan chose last step
        ("best_dist", "f8"),  # the least goal distance (cm) since the local-minimum watch began
        ("idle", "f8"),  # steps without the goal coming nearer
        ("ticks", "f8"),  # steps taken (the snapshots' clock)
        ("started", "f8"),  # 1 after the first step
        ("best_h", "f8"),  # the least heuristic distance (cm) of the watch
        ("worse", "f8"),  # steps the heuristic distance has grown running
        ("evade_to", "f8"),  # the world heading (rad) the evasion holds (NaN: to be chosen)
        ("watch_x", "f8"),  # the circling watch: where it began (cm)
        ("watch_y", "f8"),
        ("watch_turn", "f8"),  # the turn (rad) since
        ("watch_heading", "f8"),  # the last heading (rad)
        ("mover_x", "f8", (MOVERS,)),  # the movers remembered: where each was seen last (cm)
        ("mover_y", "f8", (MOVERS,)),
        ("mover_left", "f8", (MOVERS,)),  # the steps of evasion each has left
        ("seen_mover", "f8"),  # 1 once a moving obstacle has been seen: the map forgets from then on
        ("hold_left", "f8"),  # steps the last decision's command is still held (decide_every)
        ("hold_r", "f8"),  # that command (cm/s) and its fused direction (rad, robot frame then)
        ("hold_l", "f8"),
        ("hold_phi", "f8"),
    ]
)
SCRATCH = STATE.itemsize // 8  # the memory row's float64 slots before the fuzzy system's part
SEEKING, FOLLOWING = 0.0, 1.0


def fusion_system():
    """The fuzzy system that weighs the behaviours, and its hand-set parameters (D,).

    Inputs: ``near`` (cm, the nearest echo), ``detour`` (rad, the best free heading off the goal), ``mode``
    (0 seeking, 1 following).
    Outputs (zero-order Sugeno): ``seek``, ``follow``, ``avoid`` weights and ``speed`` (share of v_max).
    """
    inputs = (
        Variable("near", 0.0, 60.0, ("close", "mid", "far")),
        Variable("detour", 0.0, math.pi, ("small", "large")),
        Variable("mode", 0.0, 1.0, ("seeking", "following")),
    )
    outputs = tuple(Variable(n, 0.0, 1.0, ("value",)) for n in ("seek", "follow", "avoid", "speed"))

    def rule(when, seek, follow, avoid, speed):
        return {"if": when, "then": {"seek": seek, "follow": follow, "avoid": avoid, "speed": speed}}

    rules = [
        rule({"mode": "seeking", "near": "far"}, 1.0, 0.0, 0.0, 1.0),
        rule({"mode": "seeking", "near": "mid"}, 1.0, 0.0, 0.2, 0.8),
        rule({"mode": "seeking", "near": "close"}, 0.6, 0.0, 0.5, 0.4),
        rule({"mode": "following", "near": "far"}, 0.2, 1.0, 0.0, 0.9),
        rule({"mode": "following", "near": "mid"}, 0.0, 1.0, 0.0, 0.8),
        rule({"mode": "following", "near": "close"}, 0.0, 1.0, 0.3, 0.5),
        rule({"mode": "seeking", "detour": "large"}, 1.0, 0.0, 0.0, 0.5),
    ]
    system, constants = from_rules(inputs, outputs, rules, kind="sugeno", and_op="product")
    bells = [
        (12.0, 2.0, 0.0), (12.0, 2.0, 25.0), (20.0, 2.0, 60.0),  # near: close, mid, far
        (0.8, 2.0, 0.0), (1.2, 2.0, math.pi),  # detour: small, large
        (0.5, 2.0, 0.0), (0.5, 2.0, 1.0),  # mode: seeking, following
    ]  # fmt: skip
    return system, np.concatenate([np.ravel(bells), constants.ravel()])


INPUTS = ("near", "detour", "mode")  # the fuzzy system's inputs and outputs, in the order the step reads them
OUTPUTS = ("seek", "follow", "avoid", "speed")


def fusion_layout(system=None):
    """(names, hand-set values, lower, upper) of the whole parameter vector, each (D,), for ``system``: a
    fuzzy system and its hand-set parameters as :func:`fusion_system` returns them (default: that one)."""
    system, fuzzy_theta = fusion_system() if system is None else system
    lower, upper = system.bounds(width=(0.05, 1.0), slope=(0.5, 4.0))
    names = system.names() + tuple(name for name, *_ in CRISP)
    values = np.concatenate([fuzzy_theta, [c[1] for c in CRISP]])
    lower = np.concatenate([lower, [c[2] for c in CRISP]])
    upper = np.concatenate([upper, [c[3] for c in CRISP]])
    return names, values, lower, upper


class FusionParams(NamedTuple):
    """``ranging``: sensors and wheels; ``fuzzy`` the fuzzy system's P candidates (:class:`fuzzy.system.Compiled`);
    ``crisp`` (P, len(CRISP)); ``cones`` the mover test's sensors and cones (:class:`sim.policies.motion.Cones`);
    ``map_frames`` (F, 4) where each robot's map lies (:func:`sim.policies.mapping.map_frame`).  Robot b uses
    row b of each when it has more than one."""

    ranging: Ranging
    fuzzy: Compiled
    crisp: np.ndarray
    cones: Cones
    map_rays: MapRays
    map_frames: np.ndarray
    goal_input: bool
    boundary_following: bool
    memory: bool
    mapping: bool
    guard: bool
    decide_every: int


@njit(cache=True, inline="always")
def memory_layout(fuzzy, n_sensors):
    """Where a memory row's last parts begin: the snapshots (after the slots, the fuzzy system's inputs,
    outputs and scratch (``fuzzy``: :class:`fuzzy.system.Compiled`), and the guard's poses) and the map
    (after :data:`LAG` snapshots of ``n_sensors`` ranges)."""
    fuzzy_size = fuzzy.in_params.shape[1] + fuzzy.centres.shape[1] + scratch_size(fuzzy)
    snapshots = SCRATCH + fuzzy_size + 3 * GUARD_STEPS
    return snapshots, snapshots + LAG * (HEAD + n_sensors)


@njit(cache=True, inline="always")
def remember_mover(s, px, py, evade_s):
    """A mover seen at world point (px, py) (cm), in the robot's :data:`STATE` ``s``: the remembered one
    within SAME_MOVER_CM, else a free place or the one with least evasion left, now there with ``evade_s``
    of evasion."""
    slot, least = 0, math.inf
    for k in range(MOVERS):
        near = math.sqrt((s.mover_x[k] - px) ** 2 + (s.mover_y[k] - py) ** 2) < SAME_MOVER_CM
        if s.mover_left[k] > 0.0 and near:
            slot, least = k, -1.0
            break
        if s.mover_left[k] < least:
            slot, least = k, s.mover_left[k]
    s.mover_x[slot], s.mover_y[slot], s.mover_left[slot] = px, py, evade_s / DT_S


@njit(cache=True, inline="always")
def evasion_left(s):
    """Steps of evasion left in :data:`STATE` ``s``: the most any remembered mover has (0: not evading)."""
    left = 0.0
    for k in range(MOVERS):
        left = max(left, s.mover_left[k])
    return left


@njit(cache=True, inline="always")
def _count_down_evasion(s):
    """A step of evasion gone for every mover remembered in :data:`STATE` ``s``."""
    for k in range(MOVERS):
        s.mover_left[k] = max(s.mover_left[k] - 1.0, 0.0)


@njit(cache=True, inline="always")
def mover_direction(s, x, y, heading):
    """Direction (rad, robot frame) of the movers remembered in :data:`STATE` ``s`` from (x, y): the mean of
    their unit vectors, each weighted by 1 / its distance (the nearest counts most)."""
    sx, sy = 0.0, 0.0
    for k in range(MOVERS):
        if s.mover_left[k] > 0.0:
            dx, dy = s.mover_x[k] - x, s.mover_y[k] - y
            d2 = max(dx * dx + dy * dy, 1.0)
            sx, sy = sx + dx / d2, sy + dy / d2
    return wrap(math.atan2(sy, sx) - heading)


@njit(cache=True, inline="always")
def _closest(cx, cy, vx, vy, duration):
    """Least distance (cm) from the origin of a point at (cx, cy) cm moving at (vx, vy) cm/s for ``duration`` s."""
    t = min(max(-(cx * vx + cy * vy) / max(vx * vx + vy * vy, 1e-9), 0.0), duration)
    return math.sqrt((cx + vx * t) ** 2 + (cy + vy * t) ** 2)


@njit(cache=True, inline="always")
def mover_clearance(s, g, x, y, heading, theta, sighting_steps):
    """Least clearance (cm) over the next PREDICT_S s between the robot and each mover remembered in its
    :data:`STATE` ``s`` (``g`` the robot's :class:`sim.policies.ranging.Ranging`) if the robot turns in place
    at full speed to heading ``theta`` (rad, robot frame; forward or backward, whichever turn is smaller) and
    then drives along it at full speed.

    A mover is taken as a disc of MOVER_RADIUS_CM just beyond where it was seen last, coming straight at the
    robot at MOVER_SPEED_CM_S since then (``sighting_steps``: the steps of evasion a sighting gives, so a
    slot's steps left tell how long ago it was).  Why straight at the robot: an echo is a mover only when it
    came into space seen empty, and the movers that struck the robot came at it within 45 degrees; a
    velocity read off successive echoes is worse than that (the cones place an echo no better than their
    spacing).  Negative: the bodies would meet."""
    ux, uy = math.cos(heading + theta), math.sin(heading + theta)
    turn = min(abs(theta), math.pi - abs(theta)) * g.half_axle / g.v_max
    turn = min(turn, PREDICT_S)
    least = math.inf
    for k in range(MOVERS):
        if s.mover_left[k] <= 0.0:
            continue
        dx, dy = s.mover_x[k] - x, s.mover_y[k] - y
        d = max(math.sqrt(dx * dx + dy * dy), 1e-9)
        ex, ey = dx / d, dy / d
        ahead = MOVER_RADIUS_CM - MOVER_SPEED_CM_S * (sighting_steps - s.mover_left[k]) * DT_S
        cx, cy = dx + ex * ahead, dy + ey * ahead
        mvx, mvy = -MOVER_SPEED_CM_S * ex, -MOVER_SPEED_CM_S * ey
        near = _closest(cx, cy, mvx, mvy, turn)  # while the robot turns
        cx, cy = cx + mvx * turn, cy + mvy * turn
        near = min(near, _closest(cx, cy, mvx - g.v_max * ux, mvy - g.v_max * uy, PREDICT_S - turn))
        least = min(least, near - MOVER_RADIUS_CM - g.radius)
    return least


@njit(cache=True, inline="always")
def blocked_behind(g, ranges, phi, near_cm, m, map_at, mapping, x, y, heading):
    """Whether backing toward ``phi`` (rad, robot frame, a way out behind) would run into something: an echo
    within ``near_cm`` of a sensor looking backward (a backing robot that turns sweeps its whole back), or
    (``mapping``: the map row at ``map_at`` of ``m``) an occupied cell up to :data:`BACK_CLEAR_CM` behind
    its back along ``phi``.  The back has three infrared cones with wide gaps between them; what the robot
    mapped on its way in fills some."""
    for i in range(ranges.shape[0]):
        if ranges[i] < near_cm and g.cos_h[i] < 0.0:
            return True
    if not mapping:
        return False
    return occupied_along(m[map_at:], x, y, heading + phi, g.radius + 1.0, g.radius + BACK_CLEAR_CM)


@njit(cache=True, inline="always")
def _watch_movers(p, s, c, ranges, x, y, heading, snaps, goal_dist):
    """A moving obstacle (an echo inside space the last LAG steps' readings saw empty) is remembered, to be
    evaded for evade_s after it was seen last (each of up to MOVERS on its own); then this step's snapshot.
    Returns whether a new evasion begins."""
    g = p.ranging
    reading, angle = mover_echo(g, p.cones, ranges, x, y, heading, snaps, int(s.ticks))
    begins = False
    if reading < math.inf:
        if evasion_left(s) <= 0.0:
            s.evade_to, begins = math.nan, True  # a new evasion: its heading is chosen by the scan
        s.seen_mover = 1.0
        out_cm = g.radius + reading  # the echo from the robot's centre
        remember_mover(s, x + out_cm * math.cos(heading + angle), y + out_cm * math.sin(heading + angle), c[EVADE])
    take_snapshot(snaps[int(s.ticks) % LAG], ranges, x, y, heading, goal_dist)
    s.ticks += 1.0
    return begins


@njit(cache=True, inline="always")
def _map_goal(p, s, b, c, row, obs, ranges, bearing, goal_dist):
    """Robot b's map step (:mod:`sim.policies.mapping`, the map in ``row``): its waypoint stands in for the
    goal while the goal is out of sight.  Returns the (bearing rad, distance cm) to steer by."""
    x, y, heading = obs[X], obs[Y], obs[HEADING]
    goal_x, goal_y = goal_position(obs)
    if s.started == 0.0:
        start_map(row, p.map_frames[b if p.map_frames.shape[0] > 1 else 0], x, y, goal_x, goal_y)
    forget_steps = c[FORGET] / decision_s(p) if s.seen_mover > 0.0 else math.inf
    way_x, way_y, rest = map_waypoint(
        row, p.ranging, p.map_rays, ranges, x, y, heading, goal_x, goal_y, c[INFLATE], forget_steps
    )
    if math.isnan(way_x):
        return bearing, goal_dist
    return wrap(math.atan2(way_y - y, way_x - x) - heading), math.sqrt((way_x - x) ** 2 + (way_y - y) ** 2) + rest


@njit(cache=True, inline="always")
def _scan(p, s, c, ranges, x, y, heading, bearing, goal_dist, flee, evading):
    """The scan of DIRECTIONS headings: goal seeking heads for the free point O of least |xO| + |O goal|
    (plus a cost on turning away from its last choice), avoidance for the longest corridor away from
    ``flee`` (rad: the movers when evading, else the nearest echo).  Evading, avoidance holds the heading the
    evasion chose while it stays free and clear of the movers' predicted ways, else takes the free heading
    nearest the goal's that keeps dodge_cm clear, else the one that keeps clearest.

    Returns (seek direction rad, its heuristic distance cm, avoid direction rad, free cm toward the goal)."""
    g = p.ranging
    corridor = g.radius + c[MARGIN]  # half the width a heading must have free
    cap = min(c[LOOK], goal_dist)
    last = wrap(s.last_dir - heading)
    turn_cost = c[TURN_COST] if p.memory else 0.0
    gx, gy = goal_dist * math.cos(bearing), goal_dist * math.sin(bearing)
    away, away_score = wrap(flee + math.pi), -math.inf
    dodge_off, dodge_to, clearest = math.inf, away, -math.inf
    sighting_steps = c[EVADE] / DT_S
    to_goal = free_distance(g, ranges, bearing, corridor, cap)
    if to_goal >= cap:  # nothing in the way as far as the readings tell
        best, h = bearing, goal_dist
    else:
        best, h = bearing, math.inf
    for j in range(DIRECTIONS):
        theta = wrap(bearing + (j - DIRECTIONS // 2) * (2.0 * math.pi / DIRECTIONS))
        free = to_goal if j == DIRECTIONS // 2 else free_distance(g, ranges, theta, corridor, cap)
        score = free + 20.0 * math.cos(theta - flee - math.pi)
        if score > away_score:
            away, away_score = theta, score
        off_goal = abs(wrap(theta - bearing))
        if evading and free >= min(cap, DODGE_CM):
            clear = mover_clearance(s, g, x, y, heading, theta, sighting_steps)
            if clear >= c[DODGE] and off_goal < dodge_off:
                dodge_to, dodge_off = theta, off_goal
            elif dodge_off == math.inf and clear > clearest:
                dodge_to, clearest = theta, clear
        if to_goal >= cap or free < 2.0 * c[MARGIN]:
            continue
        ox, oy = free * math.cos(theta), free * math.sin(theta)
        cost = free + math.sqrt((gx - ox) ** 2 + (gy - oy) ** 2) + turn_cost * abs(wrap(theta - last))
        if cost < h:
            best, h = theta, cost
    if h == math.inf:
        best, h = away, 2.0 * goal_dist
    if evading:  # the heading this evasion chose, while it stays free and clear of the movers (no flip-flop)
        held = wrap(s.evade_to - heading)
        keep = not math.isnan(s.evade_to) and mover_clearance(s, g, x, y, heading, held, sighting_steps) >= c[DODGE]
        if keep and free_distance(g, ranges, held, corridor, cap) >= min(cap, DODGE_CM):
            away = held
        elif clearest > -math.inf or dodge_off < math.inf:
            away = dodge_to
        s.evade_to = heading + away
    return best, h, away, to_goal


@njit(cache=True, inline="always")
def decision_s(p):
    """The time (s) between two of the navigator's decisions (``p``: :class:`FusionParams`): the mode's, the
    watches' and the map's counters count decisions."""
    return DT_S * p.decide_every


@njit(cache=True, inline="always")
def _watch_minimum(s, c, h, goal_dist, evading, dt):
    """Whether the robot is stuck in a local minimum: the heuristic distance ``h`` (cm) growing for worse_s,
    or the goal no nearer for stall_s.  Pushed back by a mover, not held by a concave obstacle: while
    evading, the watch starts afresh."""
    s.steps += 1.0
    if evading:
        s.worse, s.idle, s.best_dist, s.best_h = 0.0, 0.0, goal_dist, h
    else:
        if s.steps > 1.0 and h > s.best_h + 1.0:
            s.worse += 1.0
        else:
            s.worse = 0.0
            s.best_h = h if s.steps <= 1.0 else min(s.best_h, h)
        if goal_dist < s.best_dist - 1.0:
            s.best_dist, s.idle = goal_dist, 0.0
        else:
            s.idle += 1.0
    return s.worse > c[WORSE_S] / dt or s.idle > c[STALL_S] / dt


@njit(cache=True, inline="always")
def _switch_mode(p, s, c, ranges, x, y, heading, bearing, goal_dist, near, near_angle, to_goal, stuck):
    """Seeking turns to following a boundary when ``stuck`` with an echo within look_cm (on the side that
    turns toward the goal); following turns the other way round when back where it began, circling or long
    without getting nearer, and leaves on TangentBug's condition after min_follow_s."""
    g, stall_steps = p.ranging, c[STALL_S] / decision_s(p)
    if s.mode == SEEKING and stuck and near < c[LOOK] and p.boundary_following and p.memory:
        left, right = wrap(near_angle - 0.5 * math.pi), wrap(near_angle + 0.5 * math.pi)
        s.side = 1.0 if abs(wrap(left - bearing)) <= abs(wrap(right - bearing)) else -1.0
        s.mode, s.steps, s.d_followed, s.follow_x, s.follow_y, s.away = FOLLOWING, 0.0, goal_dist, x, y, 0.0
        s.idle, s.watch_x, s.watch_y, s.watch_turn, s.watch_heading = 0.0, x, y, 0.0, heading
    elif s.mode == FOLLOWING:
        s.d_followed = min(s.d_followed, goal_dist)
        from_start = math.sqrt((x - s.follow_x) ** 2 + (y - s.follow_y) ** 2)
        if from_start > 3.0 * c[HOME]:
            s.away = 1.0
        elif s.away > 0.0 and from_start < c[HOME]:  # all the way round: the other way
            s.side, s.away = -s.side, 0.0
        if s.idle > 10.0 * stall_steps:  # following without getting nearer for long: the other way
            s.side, s.idle = -s.side, 0.0
        # circling where it stands (round a wall's end it cannot see): a full turn within circle_cm
        s.watch_turn += wrap(heading - s.watch_heading)
        s.watch_heading = heading
        if math.sqrt((x - s.watch_x) ** 2 + (y - s.watch_y) ** 2) > c[CIRCLE]:
            s.watch_x, s.watch_y, s.watch_turn = x, y, 0.0
        elif abs(s.watch_turn) > 2.0 * math.pi:
            s.side, s.watch_turn = -s.side, 0.0
        reach = min(to_goal, seen_free(g, ranges, bearing, 0.45))
        leave = goal_dist - reach < s.d_followed - c[LEAVE] or to_goal >= goal_dist
        if s.steps > c[MIN_FOLLOW_S] / decision_s(p) and reach > 2.0 * c[MARGIN] and leave:
            s.mode, s.steps, s.idle, s.worse = SEEKING, 0.0, 0.0, 0.0
            s.best_dist = goal_dist


@njit(cache=True, inline="always")
def _fuse(p, s, c, obs, m, map_at, weights, best, away, evading):
    """Wheel commands (v_r, v_l) cm/s and the fused direction (rad) from the fuzzy ``weights`` (seek,
    follow, avoid, speed): seeking and avoidance fuse as directions (their weighted mean), the result with
    following as wheel commands.  Evading: avoidance alone at full speed, a way out behind backed out along
    (turning round first costs the time the mover needs) unless something lies right behind
    (:func:`blocked_behind`, the map in ``m`` from ``map_at``)."""
    g, ranges, x, y, heading = p.ranging, obs[RANGES:], obs[X], obs[Y], obs[HEADING]
    w_seek, w_follow, w_avoid = max(weights[0], 0.0), max(weights[1], 0.0), max(weights[2], 0.0)
    if s.mode == SEEKING:
        w_seek, w_follow = w_seek + w_follow, 0.0
    speed = min(max(weights[3], 0.0), 1.0)
    if evading:  # out of the mover's way at full speed, whatever the fusion says
        w_seek, w_follow, w_avoid, speed = 0.0, 0.0, 1.0, 1.0
    rg = Ranging(g.cos_h, g.sin_h, g.max_range, g.radius, g.v_max, g.half_axle, c[GAIN])
    cx = w_seek * math.cos(best) + w_avoid * math.cos(away)
    cy = w_seek * math.sin(best) + w_avoid * math.sin(away)
    phi = math.atan2(cy, cx) if cx * cx + cy * cy > 1e-12 else best
    back = evading and abs(phi) > 0.5 * math.pi
    if back and blocked_behind(g, ranges, phi, c[MARGIN], m, map_at, p.mapping, x, y, heading):
        back = False
    v_r, v_l = steer_either_way(phi, speed, rg) if back else steer(phi, speed, rg)
    if s.mode == FOLLOWING and w_follow > 0.0:
        reading, angle = nearest_on_side(g, ranges, s.side, c[WANT])
        follow_r, follow_l = follow(reading, angle, s.side, c[WANT], c[LOST], rg)
        w_other = w_seek + w_avoid
        v_r = (w_other * v_r + w_follow * follow_r) / (w_other + w_follow)
        v_l = (w_other * v_l + w_follow * follow_l) / (w_other + w_follow)
    return v_r, v_l, phi


@njit(cache=True, inline="always")
def _guard(p, s, snaps, ahead, x, y, heading, v_r, v_l, phi):
    """The guard: a command (v_r, v_l) cm/s that would bring the body against an infrared echo of the last LAG
    steps (a wall's end that fell between the cones) turns the robot in place instead (toward ``phi``, rad,
    when it would barely turn), which a round robot always can.  Returns the wheel commands to drive."""
    g = p.ranging
    if not runs_into_echo(g, p.cones, snaps, int(s.ticks), x, y, heading, v_r, v_l, DT_S, ahead, GUARD_CM):
        return v_r, v_l
    spin = 0.5 * (v_r - v_l)
    if abs(spin) < GUARD_SPIN * g.v_max:
        spin = math.copysign(GUARD_SPIN * g.v_max, phi)
    return spin, -spin


@njit(cache=True, inline="always")
def _decide(p, s, b, c, obs, m, snapshots_at, map_at):
    """One decision (module docstring: map, scan, mode, fusion).  Returns the wheel commands (v_r, v_l) cm/s
    and the fused direction (rad, robot frame)."""
    g = p.ranging
    x, y, heading, bearing, goal_dist = obs[X], obs[Y], obs[HEADING], obs[GOAL_BEARING], obs[GOAL_DISTANCE]
    ranges = obs[RANGES:]
    if p.mapping:
        bearing, goal_dist = _map_goal(p, s, b, c, m[map_at:], obs, ranges, bearing, goal_dist)
    if s.started == 0.0:
        s.started, s.last_dir, s.best_dist = 1.0, heading + bearing, goal_dist
        s.follow_x, s.follow_y = x, y
    evading = evasion_left(s) > 0.0
    near, near_angle = nearest_echo(g, ranges)
    flee = mover_direction(s, x, y, heading) if evading else near_angle
    _count_down_evasion(s)
    best, h, away, to_goal = _scan(p, s, c, ranges, x, y, heading, bearing, goal_dist, flee, evading)
    stuck = _watch_minimum(s, c, h, goal_dist, evading, decision_s(p))
    _switch_mode(p, s, c, ranges, x, y, heading, bearing, goal_dist, near, near_angle, to_goal, stuck)
    # the fuzzy system's inputs, outputs and scratch live in the memory row after the state (no allocation)
    at, n_in, n_out = SCRATCH, len(INPUTS), len(OUTPUTS)
    x_in, weights = m[at : at + n_in], m[at + n_in : at + n_in + n_out]
    x_in[0], x_in[1], x_in[2] = min(near, 60.0), abs(wrap(best - bearing)) if p.goal_input else 0.0, s.mode
    q_f = b if p.fuzzy.in_params.shape[0] > 1 else 0
    infer_row(p.fuzzy, q_f, x_in, m[at + n_in + n_out : snapshots_at - 3 * GUARD_STEPS], weights)
    v_r, v_l, phi = _fuse(p, s, c, obs, m, map_at, weights, best, away, evading)
    s.last_dir = heading + best
    return v_r, v_l, phi


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def fusion_step(p, b, obs, m, out):
    """Compiled form (``sim.closed_loop``, reading the ranges); ``m`` the memory row: the robot's
    :data:`STATE`, the fuzzy system's inputs, outputs and scratch, the guard's poses, the snapshots, the map.

    Every step it watches for movers and guards its command; it decides (:func:`_decide`) every
    ``decide_every`` steps, and at once when a mover begins an evasion, and holds the command between."""
    s = m[:SCRATCH].view(STATE)[0]
    c = p.crisp[b if p.crisp.shape[0] > 1 else 0]
    x, y, heading = obs[X], obs[Y], obs[HEADING]
    ranges = obs[RANGES:]
    snapshots_at, map_at = memory_layout(p.fuzzy, ranges.shape[0])
    snaps = m[snapshots_at:map_at].reshape((LAG, HEAD + ranges.shape[0]))
    begins = False
    if p.memory:
        begins = _watch_movers(p, s, c, ranges, x, y, heading, snaps, obs[GOAL_DISTANCE])
    evading = evasion_left(s) > 0.0
    s.hold_left -= 1.0
    if s.started == 0.0 or s.hold_left <= 0.0 or begins or evading:
        s.hold_r, s.hold_l, s.hold_phi = _decide(p, s, b, c, obs, m, snapshots_at, map_at)
        s.hold_left = p.decide_every
    else:
        _count_down_evasion(s)
    v_r, v_l = s.hold_r, s.hold_l
    ahead = m[snapshots_at - 3 * GUARD_STEPS : snapshots_at].reshape((GUARD_STEPS, 3))
    if p.guard and not evading:
        v_r, v_l = _guard(p, s, snaps, ahead, x, y, heading, v_r, v_l, s.hold_phi)
    out[0], out[1] = v_r, v_l


def fusion_params(
    theta,
    *,
    system=None,
    goal_input=True,
    boundary_following=True,
    memory=True,
    mapping=True,
    guard=True,
    decide_every=1,
) -> FusionParams:
    """The compiled step's parameters for ``theta`` (D,) or (P, D) (:func:`fusion_layout` of ``system``, a
    fuzzy system and its hand-set parameters; default :func:`fusion_system`'s).  The system may have any
    terms and rules; it must read :data:`INPUTS` and give :data:`OUTPUTS` by weighted average.  The switches
    take a part away (the ablation): the fuzzy system's goal input (``detour`` held at 0), boundary
    following (never entered), the memory (no mode, no turning cost, no moving obstacles seen, no watches, no
    map, no guard), the map alone (the goal itself stands where the waypoint would), the guard alone.
    ``decide_every``: the steps from one decision to the next (1: every step)."""
    if int(decide_every) != decide_every or decide_every < 1:
        raise ValueError(f"decide_every must be a whole number of steps, 1 or more, got {decide_every}")
    fuzzy, _ = system = fusion_system() if system is None else system
    inputs, outputs = tuple(v.name for v in fuzzy.inputs), tuple(v.name for v in fuzzy.outputs)
    if (inputs, outputs) != (INPUTS, OUTPUTS) or fuzzy.defuzz != "weighted_average":
        raise ValueError(
            f"the fusion navigator reads inputs {', '.join(INPUTS)} and outputs {', '.join(OUTPUTS)} by weighted "
            f"average; this system has inputs {', '.join(inputs)}, outputs {', '.join(outputs)} ({fuzzy.defuzz})"
        )
    batch = np.atleast_2d(np.asarray(theta, dtype=np.float64))
    names = fusion_layout(system)[0]
    if batch.shape[1] != len(names):
        raise ValueError(f"theta must have {len(names)} values (fusion_layout), got shape {np.shape(theta)}")
    ranging, cones = khepera_ranging(), infrared_cones()
    return FusionParams(
        ranging,
        fuzzy.tables(batch[:, : fuzzy.n_params]).compiled(),
        np.ascontiguousarray(batch[:, fuzzy.n_params :]),
        cones,
        map_rays(ranging, cones),
        np.array([map_frame(CELLS * CELL_CM, CELLS * CELL_CM)]),
        bool(goal_input),
        bool(boundary_following),
        bool(memory),
        bool(mapping and memory),
        bool(guard and memory),
        int(decide_every),
    )


class FusionPolicy(CompiledStepPolicy):
    """The fusion navigator (module docstring) with parameters ``theta`` (D,), or (B, D) one row per robot;
    default: the hand-set values of :func:`fusion_layout`.  ``system`` and the switches as :func:`fusion_params`."""

    def __init__(self, theta=None, *, system=None, **switches):
        values = fusion_layout(system)[1] if theta is None else theta
        params = fusion_params(values, system=system, **switches)
        super().__init__(fusion_step, params, _memory_size(params))

    def for_arenas(self, arenas, arena_of):
        """This navigator with robot b's map laid over ``arenas[arena_of[b]]`` (:func:`map_frame`): the
        grid of an arena larger than 320 cm covers it, and the memory rows grow to its largest map."""
        frames = np.array([map_frame(a.width, a.height) for a in arenas])[np.asarray(arena_of, dtype=np.int64)]
        bound = copy.copy(self)
        bound.params = self.params._replace(map_frames=frames)
        bound.memory_size = _memory_size(bound.params)
        bound.reset(0)
        return bound


def _memory_size(params):
    """The float64 slots of a memory row for ``params`` (:class:`FusionParams`): up to the map, then the
    largest map of ``params.map_frames``."""
    _, map_at = memory_layout(params.fuzzy, len(params.ranging.cos_h))
    return map_at + (map_size(int(params.map_frames[:, 3].max())) if params.mapping else 0)


def state_of(memory_row):
    """The named :data:`STATE` at the head of a memory row (a view: NumPy record), to read by field."""
    return memory_row[:SCRATCH].view(STATE)[0]
