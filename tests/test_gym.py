"""KheperaNav-v0: Gymnasium's checker, the lab's episodes stepped through the env, the native vector env."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode

from sim import ArenaError, load_env, run_episode
from sim.gym import ARENA_DIR, GymPolicy, KheperaNavEnv, LabPolicy, Reward, toward_goal
from sim.policies import FusionPolicy
from sim.policies.fusion import fusion_layout

ID = "sim.gym:KheperaNav-v0"


@pytest.mark.parametrize("kwargs", [{"arena": "walls"}, {"arena": "dynamic"}, {"level": "dense", "seed": 3}])
def test_the_env_passes_gymnasiums_checker(kwargs):
    env = gym.make(ID, **kwargs)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=1)
    assert env.observation_space.contains(obs)


def test_an_arena_by_file_and_a_held_out_draw():
    by_file = gym.make(ID, arena=str(ARENA_DIR / "obstacles.yaml")).unwrapped
    assert by_file.arena == load_env(ARENA_DIR / "obstacles.yaml")
    draws = [gym.make(ID, level="dense", seed=s).unwrapped.arena for s in (3, 4, 3)]
    assert draws[0] == draws[2] and draws[0] != draws[1]
    with pytest.raises(ArenaError, match="nowhere.yaml"):
        gym.make(ID, arena="nowhere.yaml")
    with pytest.raises(ValueError, match="seed picks a held-out arena"):
        gym.make(ID, level="dense", seed=200)
    with pytest.raises(ValueError, match="reward success must be finite"):
        gym.make(ID, reward={"success": float("nan")})


def _drive(env, policy, seed=0):
    """Poses (T, 3) and rewards of one episode of ``policy`` (a LabPolicy) through ``env``."""
    obs, _ = env.reset(seed=seed)
    poses, rewards, done = [obs["pose"]], [], False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        poses.append(obs["pose"])
        rewards.append(reward)
        done = terminated or truncated
    return np.array(poses), np.array(rewards), info, terminated


@pytest.mark.parametrize("arena", ["walls", "obstacles", "dynamic"])
def test_a_lab_controller_through_the_env_drives_the_lab_episode(arena):
    """The fusion navigator (memory, a map of its own) stepped through the env gives run_episode's poses."""
    theta = fusion_layout()[1]
    env = gym.make(ID, arena=arena, wheel_limits_cm_s=(-16.7, 16.7))  # it turns in place
    poses, rewards, info, terminated = _drive(env, LabPolicy(FusionPolicy(theta), env))
    episode = run_episode(FusionPolicy(theta), env.unwrapped.arena)
    lab = episode.trajectory[["x", "y", "heading"]].to_numpy()
    assert poses.shape == lab.shape
    if env.unwrapped.arena.moving:  # the movers' clock: the env counts steps, the lab's body adds dt_s
        np.testing.assert_allclose(poses, lab, rtol=0, atol=1e-9)
    else:
        assert np.array_equal(poses, lab)
    assert info["is_success"] == bool(episode.metrics["reached"]) and terminated == (
        episode.metrics["reached"] or episode.metrics["collided"]
    )
    progress = episode.trajectory["goal_distance"].iloc[0] - episode.trajectory["goal_distance"].iloc[-1]
    assert rewards.sum() == pytest.approx(progress + 100.0 * episode.metrics["reached"], abs=1e-6)


def test_a_collision_ends_the_episode_with_its_penalty_and_the_clock_truncates():
    reward = Reward(collision=-7.0, progress_per_cm=0.0)
    env = gym.make(ID, arena="walls", reward=reward, wheel_limits_cm_s=(-16.7, 16.7)).unwrapped
    env.reset(seed=0)
    step = (np.array([-16.7, -16.7]),)  # backwards into the corner behind the start
    for _ in range(10_000):
        _, reward, terminated, truncated, info = env.step(*step)
        if terminated or truncated:
            break
    assert terminated and info["collided"] and reward == -7.0
    slow = gym.make(ID, arena="walls", wheel_limits_cm_s=(-1.0, 1.0)).unwrapped
    slow.reset(seed=0)
    ends = [slow.step(np.array([1.0, -1.0]))[3] for _ in range(slow.fleet.n_steps[0])]
    assert ends[-1] and not any(ends[:-1])  # turning in place until the arena's time limit


def test_reset_with_a_seed_repeats_a_noisy_episode_and_renders_it():
    env = gym.make(
        ID, arena="obstacles", profile="khepera_real", render_mode="rgb_array", wheel_limits_cm_s=(-16.7, 16.7)
    )
    policy = LabPolicy(FusionPolicy(fusion_layout()[1]), env)
    first, second, other = (_drive(env, policy, seed)[0] for seed in (5, 5, 6))
    assert np.array_equal(first, second) and not np.array_equal(first[: len(other)], other[: len(first)])
    image = env.render()
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3 and image.std() > 5


def _vector(n, **kwargs):
    return gym.make_vec(ID, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def test_the_vector_env_steps_each_robot_as_the_single_env_does():
    """Robot i of the vector env (held-out arena i, NEXT_STEP autoreset) sees what a single env in its arena
    sees under the same actions, through several episodes; threads change nothing."""
    rng = np.random.default_rng(0)
    actions = rng.uniform(6.7, 16.7, (700, 3, 2))
    runs = []
    for threads in (1, 2):
        envs = _vector(3, level="cluttered", threads=threads)
        assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
        obs, _ = envs.reset(seed=0)
        runs.append([(obs, None, None, None)] + [envs.step(a)[:4] for a in actions])
    assert all(np.array_equal(a[0]["pose"], b[0]["pose"]) for a, b in zip(*runs))
    for i in range(3):
        single = KheperaNavEnv(level="cluttered", seed=i)
        obs, _ = single.reset(seed=0)
        ended, episodes = False, 0
        for (vec_obs, reward, terminated, truncated), action in zip(runs[0][1:], actions):
            if ended:  # NEXT_STEP: this step resets robot i and ignores its action
                obs, _ = single.reset()
                assert reward[i] == 0.0 and not terminated[i] and not truncated[i]
                episodes += 1
            else:
                obs, r, term, trunc, _ = single.step(action[i])
                assert (reward[i], terminated[i], truncated[i]) == (r, term, trunc)
            assert np.array_equal(vec_obs["pose"][i], obs["pose"])
            ended = terminated[i] or truncated[i]
        assert episodes >= 1


def test_same_step_and_disabled_autoreset():
    actions = np.tile([-16.7, -16.7], (2, 1))  # backwards into the corner: short episodes
    same = _vector(2, arena="walls", autoreset_mode=AutoresetMode.SAME_STEP, wheel_limits_cm_s=(-16.7, 16.7))
    start, _ = same.reset(seed=0)
    for _ in range(1000):
        obs, reward, terminated, truncated, info = same.step(actions)
        if terminated.any():
            break
    assert terminated.all() and info["_final_obs"].all() and info["collided"].all()
    assert np.array_equal(obs["pose"], start["pose"]) and not np.array_equal(info["final_obs"]["pose"], obs["pose"])
    off = _vector(2, arena="walls", autoreset_mode=AutoresetMode.DISABLED, wheel_limits_cm_s=(-16.7, 16.7))
    off.reset(seed=0)
    while not off.step(actions)[2].any():
        pass
    held = off.step(actions)
    assert (held[1] == 0).all() and not held[2].any()  # an ended robot waits
    obs, _ = off.reset(options={"reset_mask": np.array([True, False])})
    assert np.array_equal(obs["pose"][0], start["pose"][0]) and np.array_equal(obs["pose"][1], held[0]["pose"][1])


def test_a_gymnasium_policy_drives_a_lab_episode():
    """toward_goal (observations -> actions) as a lab policy: the same poses through run_episode and the env."""
    arena = load_env(ARENA_DIR / "walls.yaml")
    episode = run_episode(GymPolicy(toward_goal), arena)
    env = KheperaNavEnv(arena)
    obs, _ = env.reset(seed=0)
    poses = [obs["pose"]]
    for _ in range(len(episode.trajectory) - 1):
        obs, *_ = env.step(toward_goal(obs))
        poses.append(obs["pose"])
    assert np.array_equal(np.array(poses), episode.trajectory[["x", "y", "heading"]].to_numpy())


def test_a_lab_controller_in_the_vector_env_starts_each_episode_with_a_clean_memory():
    """NEXT_STEP autoreset: the fusion navigator's second episode in walls (its map cleared for that robot
    alone) drives the poses of its first, while the other robot, started later, drives on."""
    envs = _vector(2, arena="walls", wheel_limits_cm_s=(-16.7, 16.7))
    policy = LabPolicy(FusionPolicy(fusion_layout()[1]), envs)
    obs, _ = envs.reset(seed=0)
    poses, ends = [obs["pose"]], []
    for step in range(500):
        actions = policy(obs)
        if step < 40:
            actions[1] = [-16.7, 16.7]  # robot 1 turns in place first: its episode runs behind robot 0's
        obs, _, terminated, truncated, _ = envs.step(actions)
        poses.append(obs["pose"])
        ends.append(terminated[0] or truncated[0])
    poses, first_end = np.array(poses), ends.index(True) + 1
    length = first_end + 1  # the final pose included
    second = poses[first_end + 1 : first_end + 1 + length, 0]
    assert np.array_equal(second[: length - 1], poses[: length - 1, 0])
