"""Fitness functions of a navigator's parameters: (P, D) parameter sets -> (P,) costs, lower is better.

``RolloutFitness`` (the one that works: docs/paper.md): every candidate
drives every training (arena, start) pair in one batched kinematic rollout;
a robot that reaches the goal costs the mean of its path and time over the
optimum's, one that times out costs ``failure_penalty`` plus the distance it
left to the goal over the optimum, one that collides ``collision_penalty``
(by default the failure penalty) plus that distance.

``CrmseFitness`` (the paper's equations 21-22, faithfully):
``RMSE_m = (1/z) sum_i 1/2 (m_actual - m_FW)^2`` per wheel and
``CRMSE = (RMSE_mr + RMSE_ml) / 4``, the "actual" speeds from ``ExpertPolicy``
on the states along its own path, optionally aggregated with the states the
candidates visit (DAgger-style rounds, labelled by the same expert).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .generate import jittered_starts
from .kinematic import KinematicWorld
from .policies import ExpertPolicy
from .robot import KHEPERA3
from .rollout import rollout
from .sensors import sensor_model


@dataclass
class Task:
    """Training (arena, start) pairs: ``arenas`` and, per pair, its arena index and start pose."""

    arenas: list
    arena_of: np.ndarray  # (R,)
    starts: np.ndarray  # (R, 3) x, y, heading_rad
    levels: tuple = ()  # each arena's level name, when the task is drawn from benchmark levels
    dt_s: float = 0.1  # the control step its episodes run at (s)

    @property
    def size(self) -> int:
        return int(self.arena_of.shape[0])

    @property
    def level_names(self) -> tuple:
        """The levels ``levels`` names, each once, in the order they first appear."""
        return tuple(dict.fromkeys(self.levels))

    @classmethod
    def jittered(
        cls, arenas, starts_per_arena: int, jitter_cm: float, jitter_deg: float, seed: int, levels=(), dt_s=0.1
    ):
        """Each of ``arenas`` from ``starts_per_arena`` starts, its own start jittered by up to ``jitter_cm`` and
        ``jitter_deg`` (``sim.jittered_starts``, one generator seeded ``seed`` for all)."""
        rng = np.random.default_rng(seed)
        arena_of, starts = [], []
        for i, arena in enumerate(arenas):
            for start in jittered_starts(arena, starts_per_arena, jitter_cm, jitter_deg, rng):
                arena_of.append(i)
                starts.append(start)
        starts = np.array(starts, dtype=np.float64)
        return cls(list(arenas), np.array(arena_of, dtype=np.int64), starts, tuple(levels), float(dt_s))


def episode_costs(table, failure_penalty: float, collision_penalty: float | None = None) -> np.ndarray:
    """Per-robot cost from a rollout table (see the module docstring)."""
    opt = table["optimal_length_cm"].to_numpy()
    ideal_time = opt / KHEPERA3.v_max_cm_s
    reached = table["reached"].to_numpy() == 1
    good = 0.5 * table["path_length_cm"].to_numpy() / opt + 0.5 * table["time_s"].to_numpy() / ideal_time
    collided = table["collided"].to_numpy() == 1
    penalty = np.where(collided, failure_penalty if collision_penalty is None else collision_penalty, failure_penalty)
    bad = penalty + table["goal_distance_cm"].to_numpy() / opt
    return np.where(reached, good, bad)


class RolloutFitness:
    """``population(thetas)``: a policy driving one robot per row of ``thetas`` (B, D) with that row's
    parameters (``Navigator``, ``sim.policies.FusionPolicy``).  A candidate costs its mean cost over the
    task's pairs; with a ``reference`` (D,) and a task that names its arenas' levels, the largest over the
    levels of its mean cost there over the reference's (below 1: better than the reference on every level)."""

    def __init__(
        self,
        task: Task,
        *,
        sensors,
        failure_penalty: float,
        population,
        collision_penalty: float | None = None,
        seed: int = 0,
        threads=None,
        reference: np.ndarray | None = None,
    ):
        self.task, self.sensors, self.failure_penalty = task, sensors, failure_penalty
        self.collision_penalty = collision_penalty
        self.population, self.seed, self.threads = population, seed, threads
        # with a reference (D,), a candidate costs its worst level's mean cost over the reference's there
        self.reference_levels = None if reference is None else self._level_costs(self._costs(reference))[0]

    def rollout(self, thetas: np.ndarray):
        """The rollout table of P candidates x R pairs (robot index = p * R + r)."""
        thetas = np.atleast_2d(thetas)
        P, R = thetas.shape[0], self.task.size
        policy = self.population(np.repeat(thetas, R, axis=0))
        return rollout(
            policy,
            self.task.arenas,
            np.tile(self.task.arena_of, P),
            starts=np.tile(self.task.starts, (P, 1)),
            dt_s=self.task.dt_s,
            sensors=self.sensors,
            seed=self.seed,
            threads=self.threads,
        )

    def _costs(self, thetas: np.ndarray) -> np.ndarray:
        """(P, R) per-pair costs."""
        thetas = np.atleast_2d(thetas)
        costs = episode_costs(self.rollout(thetas), self.failure_penalty, self.collision_penalty)
        return costs.reshape(thetas.shape[0], self.task.size)

    def _level_costs(self, costs: np.ndarray) -> np.ndarray:
        """(P, L) mean cost on each level's pairs, the levels in the order they first appear in the task."""
        level_of = np.asarray(self.task.levels)[self.task.arena_of]
        return np.stack([costs[:, level_of == level].mean(axis=1) for level in self.task.level_names], 1)

    def __call__(self, thetas: np.ndarray) -> np.ndarray:
        costs = self._costs(thetas)
        if self.reference_levels is None:
            return costs.mean(axis=1)
        return (self._level_costs(costs) / self.reference_levels).max(axis=1)

    def validate(self, theta: np.ndarray) -> dict:
        """One parameter set (D,) from one rollout: ``validation_cost`` (the mean cost), ``validation_success``
        (the share of the pairs reached) and, when the task names its arenas' levels, ``validation_cost_<level>``
        (the mean cost on that level's pairs)."""
        table = self.rollout(theta)
        costs = episode_costs(table, self.failure_penalty, self.collision_penalty)
        scores = {"validation_cost": float(costs.mean()), "validation_success": float(table["reached"].mean())}
        if self.task.levels:
            per_level = self._level_costs(costs[np.newaxis])[0]
            scores |= {f"validation_cost_{level}": float(c) for level, c in zip(self.task.level_names, per_level)}
        return scores


class CrmseFitness:
    def __init__(self, task: Task, *, sensors, population, dagger_rounds: int = 0, seed: int = 0):
        self.task, self.sensors, self.population, self.seed = task, sensors, population, seed
        self.model = sensor_model(sensors) if isinstance(sensors, str) else sensors
        self.experts = [ExpertPolicy(a) for a in task.arenas]
        self.dagger_rounds = dagger_rounds
        self.obs, self.labels = self._expert_states()

    def _expert_states(self):
        """Observations along the expert's own paths and its wheel speeds there."""
        obs, labels = [], []
        for r in range(self.task.size):
            a = int(self.task.arena_of[r])
            o, v = self._label(a, self._visited(self.experts[a], r))
            obs.append(o)
            labels.append(v)
        return self._stack(obs), np.concatenate(labels)

    def _visited(self, policy, r: int) -> np.ndarray:
        """The poses (T, 3) ``policy`` drives through from training pair r, until its episode ends."""
        a = int(self.task.arena_of[r])
        poses = rollout(
            policy,
            self.task.arenas,
            [a],
            starts=self.task.starts[r : r + 1],
            dt_s=self.task.dt_s,
            sensors=self.sensors,
            keep_trajectories=True,
        )[1][:, 0]
        return poses[~np.isnan(poses[:, 0])]

    def _label(self, a: int, poses: np.ndarray):
        world = KinematicWorld([self.task.arenas[a]])
        world.update_moving(0.0)
        o, _ = world.observe(poses, np.zeros(len(poses), dtype=np.int64), self.model, KHEPERA3.radius_cm)
        v_r, v_l = self.experts[a](o)
        return o, np.column_stack([v_r, v_l])

    @staticmethod
    def _stack(observations):
        keys = ("d_f", "d_l", "d_r", "goal_bearing_rad", "goal_distance_cm")
        return {k: np.concatenate([o[k] for o in observations]) for k in keys}

    def aggregate(self, theta: np.ndarray) -> None:
        """DAgger: add the states ``theta`` visits in closed loop, labelled by the expert."""
        policy = self.population(np.atleast_2d(theta))
        obs, labels = [self.obs], [self.labels]
        for r in range(self.task.size):
            o, v = self._label(int(self.task.arena_of[r]), self._visited(policy, r))
            obs.append(o)
            labels.append(v)
        self.obs, self.labels = self._stack(obs), np.concatenate(labels)

    def __call__(self, thetas: np.ndarray) -> np.ndarray:
        thetas = np.atleast_2d(thetas)
        P, N = thetas.shape[0], self.labels.shape[0]
        policy = self.population(np.repeat(thetas, N, axis=0))
        tiled = {k: np.tile(v, P) for k, v in self.obs.items()}
        v_r, v_l = policy(tiled)
        err = np.column_stack([v_r, v_l]).reshape(P, N, 2) - self.labels[None]
        rmse = 0.5 * (err**2).mean(axis=1)  # (P, 2): the paper's "RMSE" per wheel (half a mean square)
        return rmse.sum(axis=1) / 4.0
