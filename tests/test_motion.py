"""Seeing moving obstacles: an echo inside space the last readings saw empty.  Never on a static arena,
whatever the robot does; evading what it sees avoids most collisions with movers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import Recorded, Stepped

from pipeline.controllers import FusionController
from sim import generate_suite, rollout, run_episode
from sim.policies import FusionPolicy
from sim.policies.fusion import (
    FOLLOWING,
    SCRATCH,
    STATE,
    blocked_behind,
    evasion_left,
    fusion_layout,
    mover_clearance,
    mover_direction,
    remember_mover,
    state_of,
)
from sim.policies.mapping import CELL_CM, CELLS, OCCUPIED, grid_view, map_frame, map_size, start_map
from sim.policies.motion import HEAD, LAG, infrared_cones, mover_echo, runs_into_echo, take_snapshot
from sim.policies.ranging import khepera_ranging, steer, steer_either_way

GOAL_RADIUS_CM = 5.0  # the generated arenas' goal


class EvasionCount(Stepped):
    """The fusion navigator's NumPy form, counting the robot-steps on which it evades (robots still out of
    the goal: a robot whose episode ended is still stepped, standing where it stopped)."""

    def __init__(self, policy):
        super().__init__(policy)
        self.evading = 0

    def seen(self, obs, out):
        driving = np.asarray(obs["goal_distance_cm"]) > GOAL_RADIUS_CM
        self.evading += sum(evasion_left(state_of(row)) > 0.0 for row in self.policy.memory[driving])


@pytest.mark.parametrize("level", ["dense", "cluttered", "trap"])
@pytest.mark.slow
def test_no_static_arena_shows_a_mover_while_the_robot_drives_and_turns(level):
    arenas = generate_suite(level, 12, seed=5)
    counted = EvasionCount(FusionPolicy())
    rollout(counted, arenas, np.arange(len(arenas)), sensors="groups")
    assert counted.evading == 0


def test_an_echo_nearer_than_the_same_cone_read_a_moment_ago_is_a_mover_and_one_as_far_is_not():
    g = khepera_ranging()
    cones = infrared_cones()
    sensor = int(np.flatnonzero(cones.watched)[3])  # an infrared sensor looking ahead
    before = np.array(g.max_range)
    before[sensor] = 20.0
    snaps = np.zeros((LAG, HEAD + before.size))
    take_snapshot(snaps[0], before, 50.0, 50.0, 0.3, 200.0)
    now = before.copy()
    now[sensor] = 18.0  # the robot stood still: whatever echoes 2 cm nearer came in
    reading, angle = mover_echo(g, cones, now, 50.0, 50.0, 0.3, snaps, 1)
    assert reading == 18.0 and angle == pytest.approx(np.arctan2(g.sin_h[sensor], g.cos_h[sensor]))
    reading, _ = mover_echo(g, cones, before, 50.0, 50.0, 0.3, snaps, 1)
    assert reading == np.inf


def test_movers_are_remembered_apart_and_evasion_keeps_off_every_one():
    m = np.zeros(1, STATE)[0]
    remember_mover(m, 120.0, 100.0, 1.0)
    remember_mover(m, 124.0, 101.0, 1.0)  # the same one, moved on
    remember_mover(m, 200.0, 100.0, 1.0)  # another
    live = m["mover_left"] > 0
    assert sorted(zip(m["mover_x"][live], m["mover_y"][live])) == [(124.0, 101.0), (200.0, 100.0)]
    assert evasion_left(m) == 10.0  # 1 s of 0.1 s steps
    # from (150, 100), heading +y: one mover 26 cm to its left (-x), one 50 cm to its right (+x)
    heading = np.pi / 2
    assert mover_direction(m, 150.0, 100.0, heading) == pytest.approx(np.pi / 2, abs=0.15)  # the nearer one leads
    g = khepera_ranging()
    ahead, left, right = (mover_clearance(m, g, 150.0, 100.0, heading, t, 10.0) for t in (0.0, 1.2, -1.2))
    assert ahead > 5.0  # straight on, across both movers' ways
    assert left < 0.0 and right < ahead  # toward the one at -x it meets; toward the one at +x it nears


def test_evasion_predicts_a_mover_coming_at_the_robot_from_when_it_was_seen():
    g = khepera_ranging()
    just_seen, seen_before = np.zeros(2, STATE)
    remember_mover(just_seen, 130.0, 100.0, 1.0)  # an echo 20 cm to the left of a robot at (150, 100) facing +y
    remember_mover(seen_before, 130.0, 100.0, 1.0)
    seen_before["mover_left"][0] = 2.0  # seen there 0.8 s ago: it has come 6.4 cm nearer since
    heading = np.pi / 2
    straight_on = mover_clearance(just_seen, g, 150.0, 100.0, heading, 0.0, 10.0)
    # its centre 10 cm beyond the echo, 8 cm/s at the robot, which drives on at full speed: closest after 0.7 s
    assert straight_on == pytest.approx(np.hypot(-30.0 + 8.0 * 0.7, -g.v_max * 0.7) - 10.0 - g.radius, abs=0.5)
    assert mover_clearance(seen_before, g, 150.0, 100.0, heading, 0.0, 10.0) < straight_on
    assert mover_clearance(just_seen, g, 150.0, 100.0, heading, np.pi / 2, 10.0) < 0.0  # toward it: they meet
    # away from it: a quarter turn in place first (while it comes 3.4 cm nearer), then out of its reach
    away = mover_clearance(just_seen, g, 150.0, 100.0, heading, -np.pi / 2, 10.0)
    assert away == pytest.approx(30.0 - 8.0 * (np.pi / 2) * g.half_axle / g.v_max - 10.0 - g.radius, abs=1e-6)


@pytest.mark.slow
def test_evading_what_it_sees_avoids_most_collisions_with_movers():
    arenas = generate_suite("moving", 80, seed=7)
    names, values, _, _ = fusion_layout()
    blind = values.copy()
    blind[names.index("evade_s")] = 0.0
    evading = rollout(FusionPolicy(values), arenas, np.arange(len(arenas)), sensors="groups")
    not_evading = rollout(FusionPolicy(blind), arenas, np.arange(len(arenas)), sensors="groups")
    assert evading.collided.sum() <= 0.5 * not_evading.collided.sum()
    assert evading.reached.mean() > not_evading.reached.mean()


@pytest.mark.slow
def test_a_robot_pushed_back_by_a_mover_does_not_take_it_for_a_local_minimum():
    for arena in generate_suite("moving", 6, seed=7):
        recorded = Recorded(FusionPolicy())
        run_episode(recorded, arena, sensors="groups")
        memory = np.array([state_of(row) for row in recorded.rows])
        # the step evaded (the row is written after its count down)
        evading = np.array([evasion_left(row) > 0.0 for row in memory])
        assert evading.any()
        assert (memory["idle"][evading] == 0.0).all() and (memory["worse"][evading] == 0.0).all()
        entered = (memory["mode"][1:] == FOLLOWING) & (memory["mode"][:-1] != FOLLOWING)
        assert not (entered & evading[1:]).any()  # boundary following never begins while evading


@pytest.mark.slow
def test_an_evading_robot_backs_only_when_nothing_lies_right_behind_it():
    g = khepera_ranging()
    names, values, _, _ = fusion_layout()
    margin = values[names.index("margin_cm")]
    behind = g.cos_h < 0.0  # the sensors looking backward
    steps, backing = [], 0

    class Commands(Stepped):
        def seen(self, obs, out):
            steps.append((np.asarray(obs["ranges"])[0].copy(), 0.5 * (out[0][0] + out[1][0])))

    for arena in generate_suite("moving", 40, seed=7):
        run_episode(Commands(FusionPolicy()), arena, sensors="groups")
    for ranges, forward in steps:
        if forward < 0.0:
            backing += 1
            assert (ranges[behind] >= margin).all()
    assert backing > 50  # evasions backed out often enough to tell


def test_the_map_blocks_backing_into_what_it_holds_right_behind_the_robot():
    g = khepera_ranging()
    ranges = np.array(g.max_range)
    m = np.zeros(SCRATCH + 2000 + map_size(CELLS))
    map_at = m.size - map_size(CELLS)
    row = m[map_at:]
    start_map(row, np.array(map_frame(0.0, 0.0)), 100.0, 100.0, 200.0, 100.0)
    assert not blocked_behind(g, ranges, np.pi, 3.0, m, map_at, True, 100.0, 100.0, 0.0)
    behind = ranges.copy()
    behind[np.argmin(g.cos_h)] = 2.0  # an echo 2 cm behind
    assert blocked_behind(g, behind, np.pi, 3.0, m, map_at, True, 100.0, 100.0, 0.0)
    assert not blocked_behind(g, behind, np.pi, 1.5, m, map_at, True, 100.0, 100.0, 0.0)
    grid = grid_view(row)
    x0, y0 = grid.head["x0"], grid.head["y0"]
    cell = int((100.0 - 12.0 - x0) // CELL_CM) * CELLS + int((100.0 - y0) // CELL_CM)  # 12 cm behind
    grid.evidence[cell] = OCCUPIED
    assert blocked_behind(g, ranges, np.pi, 3.0, m, map_at, True, 100.0, 100.0, 0.0)
    assert not blocked_behind(g, ranges, np.pi, 3.0, m, map_at, False, 100.0, 100.0, 0.0)  # no map: not known
    assert not blocked_behind(g, ranges, np.pi / 2 + 0.2, 3.0, m, map_at, True, 100.0, 100.0, np.pi / 2)  # not that way


@pytest.mark.parametrize("phi_deg", [180.0, 150.0, -120.0, 100.0])
def test_a_way_out_behind_is_backed_out_along_not_turned_round_to(phi_deg):
    g = khepera_ranging()
    phi = np.radians(phi_deg)
    v_r, v_l = steer_either_way(phi, 1.0, g)
    forward, turn = 0.5 * (v_r + v_l), (v_r - v_l) / (2.0 * g.half_axle)
    assert forward < 0.0  # it moves at once, backward
    back = np.arctan2(np.sin(phi - np.pi), np.cos(phi - np.pi))  # phi seen from the robot's back
    assert turn * back >= 0.0 and (abs(back) < 1e-9) == (abs(turn) < 1e-9)  # its back turns toward phi
    assert steer_either_way(0.3, 1.0, g) == steer(0.3, 1.0, g)  # ahead: as steer


def test_the_guard_stops_a_drive_into_an_echo_one_cone_saw_a_moment_ago_but_not_a_turn_or_a_drive_away():
    g = khepera_ranging()
    cones = infrared_cones()
    sensor = int(np.flatnonzero(cones.watched & (np.abs(np.arctan2(g.sin_h, g.cos_h)) < 0.3))[0])  # 13 deg off ahead
    pose = (50.0, 50.0, 0.0)
    snaps = np.zeros((LAG, HEAD + g.cos_h.size))
    seen = np.array(g.max_range)
    seen[sensor] = 4.0  # a step ago an echo 4 cm ahead of that sensor
    take_snapshot(snaps[0], seen, *pose, 200.0)
    take_snapshot(snaps[1], np.array(g.max_range), *pose, 200.0)  # this step's cones miss it

    def guard(v_r, v_l, ticks=2):
        return runs_into_echo(g, cones, snaps, ticks, *pose, v_r, v_l, 0.1, np.empty((3, 3)), 0.5)

    v = g.v_max
    assert guard(v, v)  # 5 cm on in 0.3 s: into it
    assert guard(v, 0.6 * v)  # turning as it drives on
    assert not guard(v, v, ticks=0)  # no snapshot yet: nothing to keep off
    assert not guard(v, -v) and not guard(-v, v)  # turning in place comes no nearer
    assert not guard(-v, -v)  # backing away
    assert not guard(1.0, 1.0)  # 0.3 cm on: still 2 cm clear


@pytest.mark.slow
def test_the_guard_keeps_fast_turning_parameters_off_wall_ends_they_ran_into():
    theta = FusionController.theta_from_file(Path(__file__).parent / "data" / "fusion_fast_turning.yaml")
    arenas = [a for seed, k in ((21, 50), (22, 71)) for a in generate_suite("trap", k + 1, seed=seed)[k:]]
    unguarded = rollout(FusionPolicy(theta, guard=False), arenas, np.arange(len(arenas)), sensors="groups")
    guarded = rollout(FusionPolicy(theta), arenas, np.arange(len(arenas)), sensors="groups")
    assert unguarded.collided.all()
    assert not guarded.collided.any() and guarded.reached.all()
