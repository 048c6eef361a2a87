"""Gymnasium envs over the kinematic backend: ``KheperaNav-v0``, one robot, and its native vector form.

``gymnasium.make("sim.gym:KheperaNav-v0", arena="walls")`` imports this module, which registers the id;
``gymnasium.make_vec(..., num_envs=N, vectorization_mode="vector_entry_point")`` steps N robots at once
in the compiled backend (:class:`sim.fleet.Fleet`).  The spaces, the reward and the episode's end are
in docs/gym.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .arena import Arena
from .benchmark import benchmark_arenas
from .episode import sensing_and_profile
from .fleet import Fleet
from .levels import BENCHMARK_SIZE
from .loading import load_env
from .robot import KHEPERA3
from .sensors import D_MAX_CM, D_MIN_CM, sensor_model

ARENA_DIR = Path(__file__).resolve().parents[1] / "conf" / "env"  # the lab's named arenas (``arena="walls"``)
ENV_ID = "KheperaNav-v0"


@dataclass(frozen=True)
class Reward:
    """The reward of one control step: ``progress_per_cm`` per cm the goal came nearer (negative when it
    went away), plus ``success`` on reaching the goal, ``collision`` on a collision and ``per_step`` always."""

    progress_per_cm: float = 1.0
    success: float = 100.0
    collision: float = -100.0
    per_step: float = 0.0

    def __post_init__(self):
        for name in ("progress_per_cm", "success", "collision", "per_step"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"reward {name} must be finite, got {getattr(self, name)!r}")

    def __call__(self, progress_cm, reached, collided) -> np.ndarray:
        return (
            self.progress_per_cm * progress_cm
            + np.where(reached, self.success, 0.0)
            + np.where(collided, self.collision, 0.0)
            + self.per_step
        )


def named_or_file(arena) -> Arena:
    """An Arena as given, a lab arena by name (``walls``: conf/env/walls.yaml), or an arena file's path."""
    if isinstance(arena, Arena):
        return arena
    path = ARENA_DIR / f"{arena}.yaml"
    return load_env(path if path.is_file() and not Path(str(arena)).suffix else Path(arena))


def held_out(level: str, first: int, count: int) -> list[Arena]:
    """Held-out arenas ``first``, ``first + 1``, ... of ``level`` (``count`` of them, cycling after the 200)."""
    if not 0 <= first < BENCHMARK_SIZE:
        raise ValueError(f"seed picks a held-out arena, 0..{BENCHMARK_SIZE - 1}; got {first!r}")
    pool = benchmark_arenas(level, min(BENCHMARK_SIZE, first + count))
    return [pool[(first + i) % len(pool)] for i in range(count)]


def observation_space(model, width_cm: float, height_cm: float) -> spaces.Dict:
    """One robot's observation: the sensor model's three inputs and every sensor's range (cm), the goal's
    bearing (rad, robot frame, positive to the left) and distance (cm), and the odometry pose (cm, rad).
    Its bounds are an arena's of ``width_cm`` x ``height_cm`` (a vector env's: its arenas' largest)."""
    S = model.headings.shape[0]
    return spaces.Dict(
        {
            "inputs_cm": spaces.Box(D_MIN_CM, D_MAX_CM, (3,), np.float64),
            "ranges_cm": spaces.Box(np.zeros(S), model.max_range.astype(np.float64), (S,), np.float64),
            "goal_bearing_rad": spaces.Box(-math.pi, math.pi, (1,), np.float64),
            "goal_distance_cm": spaces.Box(0.0, math.hypot(width_cm, height_cm), (1,), np.float64),
            "pose": spaces.Box(
                np.array([0.0, 0.0, -math.pi]), np.array([width_cm, height_cm, math.pi]), (3,), np.float64
            ),
        }
    )


def to_gym(obs: dict) -> dict:
    """The lab's observation dict of N robots ((N,) arrays) as the env's, each entry (N, k)."""
    return {
        "inputs_cm": np.column_stack([obs["d_f"], obs["d_l"], obs["d_r"]]),
        "ranges_cm": np.array(obs["ranges"], dtype=np.float64),
        "goal_bearing_rad": np.asarray(obs["goal_bearing_rad"], dtype=np.float64).reshape(-1, 1),
        "goal_distance_cm": np.asarray(obs["goal_distance_cm"], dtype=np.float64).reshape(-1, 1),
        "pose": np.column_stack([obs["x_cm"], obs["y_cm"], obs["heading_rad"]]),
    }


def from_gym(obs: dict) -> dict:
    """The env's observation (one robot's, or N robots' with a leading axis) as the lab's dict of (N,) arrays."""
    inputs = np.asarray(obs["inputs_cm"], dtype=np.float64).reshape(-1, 3)
    pose = np.asarray(obs["pose"], dtype=np.float64).reshape(-1, 3)
    return {
        "d_f": inputs[:, 0],
        "d_l": inputs[:, 1],
        "d_r": inputs[:, 2],
        "goal_bearing_rad": np.asarray(obs["goal_bearing_rad"], dtype=np.float64).reshape(-1),
        "goal_distance_cm": np.asarray(obs["goal_distance_cm"], dtype=np.float64).reshape(-1),
        "ranges": np.asarray(obs["ranges_cm"], dtype=np.float64).reshape(inputs.shape[0], -1),
        "x_cm": pose[:, 0],
        "y_cm": pose[:, 1],
        "heading_rad": pose[:, 2],
    }


class _Robots:
    """What both envs share: the arenas, the sensor model, the profile, the reward and the fleet."""

    def _setup(self, arenas, *, sensors, profile, reward, dt_s, wheel_limits_cm_s, threads):
        if not (math.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f"dt_s must be > 0, got {dt_s!r}")
        self.arenas, self.dt_s, self.threads = arenas, float(dt_s), threads
        self.model = sensor_model(sensors) if isinstance(sensors, str) else sensors
        self._profile_name = profile
        self.reward = reward if isinstance(reward, Reward) else Reward(**(reward or {}))
        low, high = wheel_limits_cm_s or (KHEPERA3.v_min_cm_s, KHEPERA3.v_max_cm_s)
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise ValueError(f"wheel_limits_cm_s must be finite with low < high, got {(low, high)!r}")
        self.wheel_limits_cm_s = (float(low), float(high))
        self.fleet = None

    def _fleet_for(self, seed: int | None) -> Fleet:
        """The fleet, built anew when the profile is drawn from the seed (``khepera_real``)."""
        name = self._profile_name
        if self.fleet is None or (isinstance(name, str) and name != "ideal" and seed is not None):
            if self.fleet is not None:
                self.fleet.close()
            model, profile = sensing_and_profile(self.model, name, KHEPERA3, seed or 0)
            self.fleet = Fleet(self.arenas, self.arena_of, model, profile, dt_s=self.dt_s, threads=self.threads)
        return self.fleet

    def _outcome(self, obs: dict, previous_cm: np.ndarray, moved: np.ndarray):
        """Reward, terminated and truncated (N,) of a step, and the info arrays."""
        fleet = self.fleet
        distance = obs["goal_distance_cm"]
        reached = distance <= fleet.goals[:, 2]
        collided = ~reached & (fleet.clear < 0.0)
        terminated = reached | collided
        truncated = ~terminated & (fleet.step_count >= fleet.n_steps)
        reward = np.where(moved, self.reward(previous_cm - distance, reached, collided), 0.0)
        info = {"is_success": reached, "collided": collided, "clearance_cm": fleet.clear.copy()}
        return reward, terminated & moved, truncated & moved, info

    def _clip(self, actions, n: int) -> np.ndarray:
        actions = np.asarray(actions, dtype=np.float64).reshape(n, 2)
        if not np.isfinite(actions).all():
            raise ValueError("actions must be finite wheel speeds (cm/s)")
        return np.clip(actions, *self.wheel_limits_cm_s)


class KheperaNavEnv(_Robots, gym.Env):
    """One Khepera III in one arena: ``arena`` (a name of conf/env, a file or an Arena) or the held-out
    arena ``seed`` of ``level``.  Actions are (v_r, v_l) cm/s, clipped to ``wheel_limits_cm_s`` (default the
    robot's range).  ``sensors``: a sensor model's name or the model; ``profile``: ``ideal``,
    ``khepera_real`` (drawn from the seed ``reset`` is given) or a RobotProfile; ``reward``: a
    :class:`Reward` or its fields."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        arena="walls",
        *,
        level: str | None = None,
        seed: int = 0,
        sensors="groups",
        profile="ideal",
        reward=None,
        dt_s: float = 0.1,
        wheel_limits_cm_s=None,
        render_mode: str | None = None,
    ):
        arenas = held_out(level, seed, 1) if level else [named_or_file(arena)]
        self._setup(
            arenas,
            sensors=sensors,
            profile=profile,
            reward=reward,
            dt_s=dt_s,
            wheel_limits_cm_s=wheel_limits_cm_s,
            threads=1,
        )
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.arena, self.arena_of, self.render_mode = arenas[0], np.zeros(1, np.int64), render_mode
        self.observation_space = observation_space(self.model, self.arena.width, self.arena.height)
        self.action_space = spaces.Box(*self.wheel_limits_cm_s, (2,), np.float64)
        self._obs, self._poses = None, []

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        fleet = self._fleet_for(seed)
        obs = fleet.step(np.zeros((1, 2)), np.ones(1, dtype=bool), self.np_random)
        self._obs, self._poses = obs, [fleet.state[0].copy()]
        return _one(to_gym(obs)), {}

    def step(self, action):
        if self._obs is None:
            raise RuntimeError("call reset() before step()")
        previous = self._obs["goal_distance_cm"]
        obs = self.fleet.step(self._clip(action, 1), np.zeros(1, dtype=bool), self.np_random)
        reward, terminated, truncated, info = self._outcome(obs, previous, np.ones(1, dtype=bool))
        self._obs = obs
        self._poses.append(self.fleet.state[0].copy())
        info = {key: value[0].item() for key, value in info.items()}
        return _one(to_gym(obs)), float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def render(self):
        """The lab's episode picture (``sim.plot_episodes``) of the episode so far, an (H, W, 3) uint8 image."""
        if self.render_mode != "rgb_array":
            return None
        import pandas as pd
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        from .plots import plot_episodes

        poses = pd.DataFrame(np.array(self._poses), columns=["x", "y", "heading"])
        fig = plot_episodes(self.arena, [poses], ["robot"], colours=["tab:blue"])
        canvas = FigureCanvasAgg(fig)
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()

    def close(self):
        if self.fleet is not None:
            self.fleet.close()


def _one(obs: dict) -> dict:
    return {key: value[0] for key, value in obs.items()}


class KheperaNavVectorEnv(_Robots, VectorEnv):
    """N robots stepped at once in the compiled kinematic backend, robot i in ``arenas[i]`` (names, files or
    Arenas), in the held-out arenas ``seed``, ``seed + 1``, ... of ``level``, or all in ``arena``.

    ``autoreset_mode``: ``NEXT_STEP`` (the default: the step after an episode ends resets that robot and
    ignores its action), ``SAME_STEP`` (it resets in the step that ended it; the last observation is in
    ``info["final_obs"]``) or ``DISABLED`` (``reset(options={"reset_mask": mask})`` resets robots).
    ``threads``: threads the robots are sensed on; the results do not depend on it.  The default, one, is the
    fastest for up to about 2,000 robots: a step of a few hundred robots is shorter than the hand-off.
    Other settings as :class:`KheperaNavEnv`.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        arena="walls",
        *,
        arenas=None,
        level: str | None = None,
        seed: int = 0,
        sensors="groups",
        profile="ideal",
        reward=None,
        dt_s: float = 0.1,
        wheel_limits_cm_s=None,
        autoreset_mode=AutoresetMode.NEXT_STEP,
        threads: int = 1,
    ):
        if not (isinstance(num_envs, int) and num_envs >= 1):
            raise ValueError(f"num_envs must be an int >= 1, got {num_envs!r}")
        if arenas is not None:
            if len(arenas) != num_envs:
                raise ValueError(f"arenas must list one arena per env ({num_envs}), got {len(arenas)}")
            own, arena_of = [named_or_file(a) for a in arenas], np.arange(num_envs)
        elif level:
            own, arena_of = held_out(level, seed, min(num_envs, BENCHMARK_SIZE)), np.arange(num_envs) % BENCHMARK_SIZE
        else:
            own, arena_of = [named_or_file(arena)], np.zeros(num_envs, np.int64)
        self._setup(
            own,
            sensors=sensors,
            profile=profile,
            reward=reward,
            dt_s=dt_s,
            wheel_limits_cm_s=wheel_limits_cm_s,
            threads=threads,
        )
        self.num_envs, self.arena_of = num_envs, np.asarray(arena_of, dtype=np.int64)
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        self.single_observation_space = observation_space(
            self.model, max(a.width for a in own), max(a.height for a in own)
        )
        self.single_action_space = spaces.Box(*self.wheel_limits_cm_s, (2,), np.float64)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._obs, self._ended = None, np.zeros(num_envs, dtype=bool)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._np_random, self._np_random_seed = gym.utils.seeding.np_random(seed)
        fleet = self._fleet_for(seed)
        mask = (options or {}).get("reset_mask")
        restart = np.ones(self.num_envs, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
        hold = np.full((self.num_envs, 2), np.nan)
        obs = fleet.step(hold, restart, self.np_random)
        self._obs = obs if self._obs is None or mask is None else _where(restart, obs, self._obs)
        self._ended &= ~restart
        return to_gym(self._obs), {}

    def step(self, actions):
        if self._obs is None:
            raise RuntimeError("call reset() before step()")
        command = self._clip(actions, self.num_envs)
        restart = self._ended if self.autoreset_mode == AutoresetMode.NEXT_STEP else np.zeros(self.num_envs, bool)
        previous = self._obs["goal_distance_cm"]
        if self.autoreset_mode == AutoresetMode.DISABLED:
            command[self._ended] = np.nan  # an ended robot waits for reset(options={"reset_mask": ...})
        obs = self.fleet.step(command, restart, self.np_random)
        moved = ~restart & ~np.isnan(command[:, 0])
        reward, terminated, truncated, info = self._outcome(obs, previous, moved)
        ended = terminated | truncated
        if self.autoreset_mode == AutoresetMode.SAME_STEP and ended.any():
            info["final_obs"] = to_gym(obs)
            info["_final_obs"] = ended
            fresh = self.fleet.step(np.full((self.num_envs, 2), np.nan), ended, self.np_random)
            obs = _where(ended, fresh, obs)
        self._obs, self._ended = obs, ended | (self._ended & ~restart & ~moved)
        info.update({f"_{key}": np.ones(self.num_envs, dtype=bool) for key in list(info) if not key.startswith("_")})
        return to_gym(obs), reward, terminated, truncated, info

    def close_extras(self, **kwargs):
        if self.fleet is not None:
            self.fleet.close()


def _where(mask: np.ndarray, new: dict, old: dict) -> dict:
    """Robot b's entries from ``new`` where ``mask[b]``, else from ``old`` (observation dicts of N robots)."""
    return {key: np.where(mask.reshape(-1, *([1] * (np.ndim(new[key]) - 1))), new[key], old[key]) for key in new}


class LabPolicy:
    """A lab policy (``sim.policies``, or a controller's ``policy(...)``) acting on ``env``'s observations.

    Called with one robot's observation it gives its action (2,); with a vector env's, the actions (N, 2)
    cm/s.  A robot whose episode is at its first step (after ``reset`` or an autoreset) starts with a clean
    memory, as in the lab's loops; a policy that reads the map gets the env's arenas.  A policy's
    ``gave_up`` is not passed on: the env has no such ending.  Its actions are clipped to the policy's own
    ``wheel_limits_cm_s`` (the lab's loops clip to those): make the env with the same limits.
    """

    def __init__(self, policy, env):
        self.env = getattr(env, "unwrapped", env)
        self.n_robots = len(self.env.arena_of)
        bound = policy.for_arenas(self.env.arenas, self.env.arena_of) if hasattr(policy, "for_arenas") else policy
        self.policy = bound
        self.wheel_limits_cm_s = getattr(bound, "wheel_limits_cm_s", self.env.wheel_limits_cm_s)
        self.reset()

    def reset(self) -> None:
        """Every robot's memory cleared."""
        if hasattr(self.policy, "reset"):
            self.policy.reset(self.n_robots)

    def __call__(self, obs: dict) -> np.ndarray:
        fleet = self.env.fleet
        fresh = fleet.step_count == 0 if fleet is not None else np.ones(self.n_robots, dtype=bool)
        if fresh.any() and hasattr(self.policy, "reset"):
            memory = getattr(self.policy, "memory", None)  # a compiled step's rows: zero is a clean start
            if fresh.all():
                self.reset()
            elif memory is not None and memory.shape[0] == self.n_robots:
                memory[fresh] = 0.0
            else:
                raise ValueError(f"{type(self.policy).__name__} cannot clear one robot's memory of several")
        command = self.policy(from_gym(obs))
        actions = np.clip(np.column_stack([np.ravel(command[0]), np.ravel(command[1])]), *self.wheel_limits_cm_s)
        return actions[0] if np.ndim(obs["pose"]) == 1 else actions


class GymPolicy:
    """A Gymnasium-side policy as a lab policy: ``act`` maps the env's observations of N robots (a dict of
    (N, k) arrays, :func:`to_gym`) to actions (N, 2) v_r, v_l cm/s.  So it drives in ``run_episode``,
    ``rollout`` and the pipeline (``controller=gym_policy``)."""

    def __init__(self, act):
        if not callable(act):
            raise ValueError(f"a Gymnasium policy must be callable (observations -> actions), got {act!r}")
        self.act = act

    def __call__(self, obs: dict):
        actions = np.asarray(self.act(to_gym(obs)), dtype=np.float64).reshape(-1, 2)
        return actions[:, 0], actions[:, 1]


def toward_goal(obs: dict, *, gain_per_rad: float = 8.0) -> np.ndarray:
    """A Gymnasium-side policy that ignores obstacles: it steers toward the goal at the robot's top speed,
    slowing the inner wheel by ``gain_per_rad`` cm/s per rad of bearing.  Observations of one robot or of N;
    actions (2,) or (N, 2) cm/s."""
    bearing = np.asarray(obs["goal_bearing_rad"], dtype=np.float64).reshape(-1)
    top = KHEPERA3.v_max_cm_s
    v_r = top - gain_per_rad * np.maximum(-bearing, 0.0)
    v_l = top - gain_per_rad * np.maximum(bearing, 0.0)
    actions = np.column_stack([v_r, v_l])
    return actions[0] if np.ndim(obs["pose"]) == 1 else actions


if ENV_ID not in gym.registry:
    gym.register(id=ENV_ID, entry_point=KheperaNavEnv, vector_entry_point=KheperaNavVectorEnv)
