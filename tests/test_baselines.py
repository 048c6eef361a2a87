"""The baselines in sim/policies: each one's own behaviour, compiled and stepped from Python alike."""

from __future__ import annotations

import numpy as np
import pytest
from scenes import CUP, DISC, PEN, open_arena, wall

from sim import ExpertPolicy, generate_suite, parse_arena, rollout, run_episode
from sim.policies import ApfPolicy, Bug2Policy, DwaPolicy, StraightPolicy, TangentBugPolicy
from sim.policies.dwa import V_L, V_R


def test_straight_turns_in_place_toward_a_goal_behind_it_and_drives_the_straight_line():
    ep = run_episode(StraightPolicy(), open_arena(heading_deg=180.0))
    assert ep.metrics["reached"] == 1
    assert (ep.trajectory[["v_r", "v_l"]].min() < 0).any()  # a wheel ran backwards: it turned on the spot
    assert ep.metrics["path_length_cm"] < 1.02 * 175  # 180 cm less the goal's radius, as the crow flies


def test_straight_sees_nothing_and_collides_with_what_stands_in_the_way():
    ep = run_episode(StraightPolicy(), open_arena(DISC, heading_deg=180.0))
    assert ep.metrics["collided"] == 1


def test_straight_fails_the_traps_the_expert_solves():
    traps = generate_suite("trap", 6, seed=2)
    floor = rollout(StraightPolicy(), traps, np.arange(6))
    assert floor["reached"].sum() == 0
    assert all(run_episode(ExpertPolicy(a), a).metrics["reached"] == 1 for a in traps[:3])


@pytest.mark.slow
def test_straight_under_physics_turns_in_place_and_reaches_the_goal():
    ep = run_episode(StraightPolicy(), open_arena(heading_deg=180.0), backend="pybullet")
    assert ep.metrics["reached"] == 1 and ep.metrics["path_length_cm"] < 1.05 * 175


def test_apf_passes_the_disc_that_straight_runs_into():
    ep = run_episode(ApfPolicy(), open_arena(DISC, heading_deg=180.0))
    assert ep.metrics["reached"] == 1 and ep.metrics["min_clearance_cm"] > 2.0
    assert run_episode(StraightPolicy(), open_arena(DISC, heading_deg=180.0)).metrics["collided"] == 1


def test_apf_detects_a_stall_and_escapes_on_alternate_sides():
    policy = ApfPolicy(window_s=1.0, escape_s=0.5)  # a window of 10 steps, an escape of 5
    policy.reset(1)
    wall_ahead = np.full((1, 14), 400.0)
    wall_ahead[0, 2] = 25.0  # us_front sees a wall straight ahead; the goal lies beyond it
    obs = {key: np.array([150.0]) for key in ("d_f", "d_l", "d_r")}  # a whole observation, as every loop gives
    obs.update(goal_bearing_rad=np.zeros(1), goal_distance_cm=np.array([100.0]), heading_rad=np.zeros(1))
    obs.update(ranges=wall_ahead, x_cm=np.array([50.0]), y_cm=np.array([50.0]))
    sides, left = [], 0.0
    for _ in range(40):  # standing still: every window is a stall
        policy(obs)
        if policy.memory[0, 3] > left:  # an escape started (its steps left went up)
            sides.append(policy.memory[0, 4])
        left = policy.memory[0, 3]
    assert len(sides) >= 2 and sides[0] == -sides[1]  # it tries one side, then the other
    moving = dict(obs)
    policy.reset(1)
    for k in range(40):  # driving on: no stall
        moving["x_cm"] = np.array([50.0 + 1.5 * k])
        policy(moving)
        assert policy.memory[0, 3] <= 0


COMPARED = [StraightPolicy, ApfPolicy, DwaPolicy, Bug2Policy, TangentBugPolicy]
LEVELS = ["sparse", "cluttered"]
STEPPED_FROM_PYTHON = """
import json, sys
import numpy as np
sys.path.insert(0, "tests")
from conftest import Stepped
from test_baselines import COMPARED, LEVELS
from sim import generate_suite, rollout
out = {}
for make in COMPARED:
    for level in LEVELS:
        table = rollout(Stepped(make()), generate_suite(level, 8, seed=4), np.arange(8))
        out[make.__name__ + level] = [list(table["outcome"]), table["path_length_cm"].tolist()]
json.dump(out, sys.stdout)
"""


@pytest.fixture(scope="module")
def stepped_from_python():
    """Every compared policy stepped from Python over the NumPy world, in a process whose NumPy runs without
    its SIMD code paths beyond the baseline: with AVX-512, NumPy's vectorised maths rounds differently from
    the C library the compiled loop calls, in the last bit, and a policy's branch can amplify that into
    another path (one TangentBug path of the 80 did).  {policy name + level: (outcomes, path lengths cm)}."""
    import json
    import os
    import subprocess
    import sys
    from pathlib import Path

    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    extra = [feature for feature in __cpu_dispatch__ if __cpu_features__.get(feature)]
    env = dict(os.environ, NPY_DISABLE_CPU_FEATURES=" ".join(extra))
    root = Path(__file__).resolve().parents[1]
    done = subprocess.run(
        [sys.executable, "-c", STEPPED_FROM_PYTHON], cwd=root, env=env, capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout)


@pytest.mark.parametrize("make", COMPARED)
@pytest.mark.parametrize("level", LEVELS)
@pytest.mark.slow
def test_the_compiled_form_drives_as_the_numpy_one(make, level, stepped_from_python):
    fast = rollout(make(), generate_suite(level, 8, seed=4), np.arange(8))
    outcomes, lengths = stepped_from_python[make.__name__ + level]
    assert list(fast["outcome"]) == outcomes
    # a path amplifies any last-bit difference left between the two worlds: within 0.01 mm
    np.testing.assert_allclose(fast["path_length_cm"], lengths, rtol=0, atol=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("make", [ApfPolicy, DwaPolicy, Bug2Policy, TangentBugPolicy])
def test_each_sensing_baseline_under_physics_passes_the_disc(make):
    ep = run_episode(make(), open_arena(DISC, heading_deg=180.0), backend="pybullet")
    assert ep.metrics["reached"] == 1 and ep.metrics["collided"] == 0


@pytest.mark.parametrize("make", [Bug2Policy, TangentBugPolicy])
def test_the_bugs_leave_the_cup_that_traps_straight_and_apf(make):
    assert run_episode(StraightPolicy(), open_arena(CUP, heading_deg=180.0)).metrics["reached"] == 0
    assert run_episode(ApfPolicy(), open_arena(CUP, heading_deg=180.0)).metrics["reached"] == 0
    ep = run_episode(make(), open_arena(CUP))
    assert ep.metrics["reached"] == 1 and ep.metrics["collided"] == 0
    inside = ep.trajectory[(ep.trajectory.x > 130) & (ep.trajectory.x < 170)]
    assert ((inside.y > 60) & (inside.y < 140)).any()  # it went into the cup, and came out of it


@pytest.mark.parametrize("make", [Bug2Policy, TangentBugPolicy])
def test_the_bugs_give_up_when_they_come_back_round_to_where_they_began_following(make):
    ep = run_episode(make(), open_arena(PEN))
    assert ep.metrics["gave_up"] == 1 and ep.metrics["collided"] == 0
    assert ep.metrics["time_s"] < 50.0  # it gave up, it did not run out of time


def test_tangentbug_follows_the_boundary_toward_the_goal_side():
    for goal_y, toward in ((130.0, 1), (70.0, -1)):
        arena = parse_arena(
            {
                "name": "wall across",
                "arena": {"width": 300, "height": 200},
                "start": {"x": 60, "y": 100, "heading_deg": 0},
                "goal": {"x": 240, "y": goal_y, "radius": 5},
                # a long wall across the way, its middle a little off the goal's side
                "obstacles": [wall((150, 100 - toward * 75), (150, 100 + toward * 55))],
            }
        )
        ep = run_episode(TangentBugPolicy(), arena)
        assert ep.metrics["reached"] == 1 and ep.metrics["collided"] == 0
        at_wall = ep.trajectory.iloc[(ep.trajectory.x - 150).abs().argmin()]
        assert toward * (at_wall.y - 100) > 55  # round the end on the goal's side


def test_dwa_never_commands_outside_its_window():
    policy = DwaPolicy()
    commands, windows = [], []

    class Watched:
        wheel_limits_cm_s = policy.wheel_limits_cm_s

        def reset(self, n_robots):
            policy.reset(n_robots)

        def __call__(self, obs):
            windows.append(policy.window(policy.memory[0]))
            v_r, v_l, gave_up = policy(obs)
            commands.append((v_r[0], v_l[0]))
            return v_r, v_l, gave_up

    for arena in generate_suite("dense", 3, seed=5):
        commands.clear(), windows.clear()
        run_episode(Watched(), arena)
        assert len(commands) > 100
        for (v_r, v_l), ((r_lo, r_hi), (l_lo, l_hi)) in zip(commands, windows):
            assert r_lo - 1e-9 <= v_r <= r_hi + 1e-9 and l_lo - 1e-9 <= v_l <= l_hi + 1e-9
        steps = np.abs(np.diff(np.array([(0.0, 0.0)] + commands), axis=0))  # from standing still
        assert steps.max() <= policy.params.dv + 1e-9  # no wheel changes faster than the acceleration limit
        assert steps.max() > 0.5 * policy.params.dv  # and it does use its window
        assert policy.memory[0, V_R] == commands[-1][0] and policy.memory[0, V_L] == commands[-1][1]


def test_dwa_passes_the_disc_and_keeps_off_it():
    ep = run_episode(DwaPolicy(), open_arena(DISC, heading_deg=180.0))
    assert ep.metrics["reached"] == 1 and ep.metrics["min_clearance_cm"] > 1.0


@pytest.mark.slow
def test_the_functions_that_take_a_policy_step_are_cached_by_its_signature_for_the_next_process():
    """numba types a function argument by its address, which no later process finds: a kernel taking a step
    compiled afresh in every process, and an index keyed by addresses piled up and once crashed on re-saving
    ("underlying object has vanished").  ``by_signature`` types the step by its signature: a second process
    finds the first one's compiled loops on disk, the closed loop's and the NumPy form's."""
    import subprocess
    import sys

    script = (
        "from sim import generate_suite, rollout, run_episode; from sim.closed_loop import closed_loop; "
        "from sim.policies import ApfPolicy; from sim.policies.ranging import _step_all; "
        "arena = generate_suite('sparse', 1, seed=3); rollout(ApfPolicy(), arena, [0]); "
        "run_episode(ApfPolicy(), arena[0]); "
        "print(*(sum(k.stats.cache_hits.values()) for k in (closed_loop, _step_all)), "
        "all('Dispatcher' not in str(s) for k in (closed_loop, _step_all) for s in k.overloads))"
    )
    runs = [
        subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True) for _ in range(2)
    ]
    assert runs[1].stdout.split() == ["1", "1", "True"], [r.stdout for r in runs]
