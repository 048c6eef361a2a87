"""Where the fusion navigator's closed loop spends its time, per robot-step (µs, medians of 5), this machine.

    python bench/fusion_profile.py [LEVEL ...]      (default: dense moving)

numba has no profiler, so the stages are timed apart on the same inputs: every robot's observations and
commands on 100 arenas of a level are recorded once (the hand-set navigator stepped from Python), then

- the compiled closed loop (``sim.rollout``, one thread) gives the whole step: sensing, the policy, motion;
- the policy alone is the compiled step replayed over the recorded observations (the same memory it had);
- each stage alone is its own kernel replayed over them: the map's record of the readings, record and
  plan, the waypoint on top; the mover test; the guard on the recorded commands; the 36-heading scan;
- the closed loop again with the navigator deciding every 3 steps (``decide_every=3``), its own episodes;
- how often the map plans by its rule (a cell turned, or the robot off the last search's tree), how many
  cells a plan settles, and what a plan costs (the replay with its plans less the one that only counts them).

Sensing and motion are the closed loop less the policy.  One thread; the stages do not share caches as
they do inside the step, so their sum need not match the step.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from numba import njit

from sim import generate_suite, rollout
from sim.observation import GOAL_BEARING, GOAL_DISTANCE, HEADING, RANGES, X, Y
from sim.policies import FusionPolicy, mapping, motion
from sim.policies.fusion import DIRECTIONS, GUARD_CM, GUARD_STEPS
from sim.policies.ranging import free_distance, goal_position, wrap

OBS_KEYS = ("d_f", "d_l", "d_r", "goal_bearing_rad", "goal_distance_cm", "x_cm", "y_cm", "heading_rad")


class Recorder:
    """A policy stepped from Python that keeps every step's observation rows and commands (B, 8 + S + 2)."""

    def __init__(self, policy):
        self.policy, self.wheel_limits_cm_s, self.rows = policy, policy.wheel_limits_cm_s, []

    def reset(self, n_robots):
        self.policy.reset(n_robots)

    def __call__(self, obs):
        out = self.policy(obs)
        columns = [np.asarray(obs[k], dtype=np.float64).reshape(-1) for k in OBS_KEYS]
        self.rows.append(np.column_stack(columns + [obs["ranges"], out[0], out[1]]))
        return out


@njit
def replay_step(step, params, rows, ends, memory_size):
    out = np.zeros(3)
    for b in range(rows.shape[1]):
        m = np.zeros(memory_size)
        for t in range(ends[b]):
            step(params, b, rows[t, b, :-2], m, out)


@njit
def replay_map(params, rows, ends, stage):
    """stage 0: record the readings; 1: and count the plans the map's rule calls for
    (``mapping.replan_due``); 2: and make them; 3: the map's whole step
    (``map_waypoint``: the waypoint on top).  Returns (plans, cells the plans settled)."""
    g = params.ranging
    plans, settled = 0, 0
    for b in range(rows.shape[1]):
        row = np.zeros(mapping.map_size(mapping.CELLS))
        for t in range(ends[b]):
            obs = rows[t, b]
            x, y, heading = obs[X], obs[Y], obs[HEADING]
            goal_x, goal_y = goal_position(obs)
            if t == 0:
                mapping.start_map(row, params.map_frames[0], x, y, goal_x, goal_y)
            ranges = obs[RANGES:-2]
            if stage == 3:
                mapping.map_waypoint(row, g, params.map_rays, ranges, x, y, heading, goal_x, goal_y, 5.0, 100.0)
                continue
            mapping.record(row, g, params.map_rays, ranges, x, y, heading)
            grid = mapping.as_map(row)
            head = grid.head
            if stage >= 1 and mapping.replan_due(grid, x, y):
                plans += 1
                if stage == 2:
                    mapping.plan(row, x, y, goal_x, goal_y, 5.0, 100.0)
                    settled += np.sum(grid.mask == mapping.SETTLED)
                head.stale = 0.0
            head.steps += 1.0
    return plans, settled


@njit
def replay_snapshots(params, rows, ends, stage):
    """stage 0: the snapshots alone; 1: and the mover test; 2: and the guard on the recorded commands."""
    g = params.ranging
    found = 0
    for b in range(rows.shape[1]):
        snaps = np.zeros((motion.LAG, motion.HEAD + rows.shape[2] - 10))
        ahead = np.empty((GUARD_STEPS, 3))
        for t in range(ends[b]):
            obs = rows[t, b]
            x, y, heading, ranges = obs[X], obs[Y], obs[HEADING], obs[RANGES:-2]
            if stage == 1:
                found += motion.mover_echo(g, params.cones, ranges, x, y, heading, snaps, t)[0] < math.inf
            motion.take_snapshot(snaps[t % motion.LAG], ranges, x, y, heading, obs[GOAL_DISTANCE])
            if stage == 2:
                found += motion.runs_into_echo(
                    g, params.cones, snaps, t + 1, x, y, heading, obs[-2], obs[-1], 0.1, ahead, GUARD_CM
                )
    return found


@njit
def replay_scan(params, rows, ends):
    g = params.ranging
    total = 0.0
    for b in range(rows.shape[1]):
        for t in range(ends[b]):
            obs = rows[t, b]
            for j in range(DIRECTIONS):
                theta = wrap(obs[GOAL_BEARING] + (j - DIRECTIONS // 2) * (2.0 * math.pi / DIRECTIONS))
                total += free_distance(g, obs[RANGES:-2], theta, g.radius + 3.0, 60.0)
    return total


def median_s(fn, *args, repeats=5):
    fn(*args)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def profile(level: str) -> None:
    arenas = generate_suite(level, 100, seed=5)
    policy = FusionPolicy()
    recorder = Recorder(policy)
    table = rollout(recorder, arenas, np.arange(len(arenas)))
    rows = np.ascontiguousarray(np.stack(recorder.rows))
    ends = np.minimum(np.round(table["time_s"].to_numpy() / 0.1).astype(np.int64), rows.shape[0])
    steps = int(ends.sum())
    step, params, memory_size, _ = policy.compiled()

    def loop(policy=policy):
        rollout(policy, arenas, np.arange(len(arenas)), threads=1)

    us = 1e6 / steps
    whole = median_s(loop) * us
    every_3 = FusionPolicy(decide_every=3)
    steps_3 = int(np.round(rollout(every_3, arenas, np.arange(len(arenas)))["time_s"].to_numpy() / 0.1).sum())
    whole_3 = median_s(loop, every_3) * 1e6 / steps_3
    policy_us = median_s(replay_step, step, params, rows, ends, memory_size) * us
    record, counted, planned, mapped = (median_s(replay_map, params, rows, ends, s) * us for s in range(4))
    snaps, movers, guard = (median_s(replay_snapshots, params, rows, ends, s) * us for s in (0, 1, 2))
    scan = median_s(replay_scan, params, rows, ends) * us
    plans, settled = replay_map(params, rows, ends, 2)
    chances = int(np.sum((ends + mapping.REPLAN_STEPS - 1) // mapping.REPLAN_STEPS))
    print(f"\n{level}: {steps:,} robot-steps on {len(arenas)} arenas, µs per robot-step (share of the loop)")
    lines = [
        ("closed loop", whole),
        ("  sensing, motion, the loop", whole - policy_us),
        ("  the navigator's step", policy_us),
        ("    map: record the readings", record),
        ("    map: plan (A*, every 5 steps when stale)", planned - record),
        ("    map: the waypoint", mapped - planned),
        ("    movers: the echo test", movers - snaps),
        ("    guard", guard - snaps),
        ("    scan: 36 headings' free corridors", scan),
        ("    the rest (fusion, mode, evasion)", policy_us - (mapped + movers + guard - 2 * snaps + scan)),
        ("closed loop, deciding every 3 steps", whole_3),
    ]
    for label, value in lines:
        print(f"  {label:46s} {value:7.2f}  {100 * value / whole:5.1f} %")
    print(
        f"  the map plans at {plans / steps:.3f} of the robot-steps ({plans / chances:.0%} of its chances, every "
        f"{mapping.REPLAN_STEPS} steps), {settled / max(plans, 1):.0f} cells settled "
        f"and {(planned - counted) * steps / max(plans, 1):.1f} µs a plan"
    )


if __name__ == "__main__":
    from sim_bench import drop_stale_caches  # bench/ is the script's folder

    drop_stale_caches()
    for name in sys.argv[1:] or ["dense", "moving"]:
        profile(name)
