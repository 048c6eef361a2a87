"""Tuning pieces: the fitnesses, the cache key, every tuner at its budget, the re-implemented baselines."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fuzzy import PAPER_INITIAL, PAPER_TUNED, Navigator
from pipeline import tuning
from pipeline.baselines import Cherroun2013, Faisal2013
from pipeline.fitness import CrmseFitness, RolloutFitness, episode_costs
from sim import load_env, run_episode

ENV_DIR = Path(__file__).parents[1] / "conf" / "env"
NAV = {"gain_per_rad": 2.0, "defuzz": "weighted_average", "and_op": "min"}
TRAINING = {"arenas": ["walls"], "sparse": 1, "dense": 0, "starts_per_arena": 2, "jitter_cm": 5.0,
            "jitter_deg": 10.0, "max_time_s": 40.0, "validation_sparse": 1, "validation_dense": 0}
BOUNDS = {"input_a": [30, 65], "input_b": [1, 3.5], "input_c": [20, 150], "output_a": [2, 5], "output_b": [1, 3.5],
          "output_c": [6.7, 16.7]}


def optimiser(**overrides):
    base = {"name": "wdo", "pop_size": 4, "max_iter": 2, "seeds": [0], "fitness": "rollout", "failure_penalty": 20.0,
            "dagger_rounds": 0, "RT": 3.0, "g": 0.2, "alpha": 0.4, "c": 0.4, "u_max": 0.3, "bounds": BOUNDS,
            "training": TRAINING}
    return {**base, **overrides}


@pytest.fixture(scope="module")
def task():
    return tuning.training_task(TRAINING, seed=0)


def test_the_training_task_has_named_and_generated_arenas_from_jittered_starts(task):
    assert [a.name for a in task.arenas][0] == "walls" and len(task.arenas) == 2
    assert task.size == 4 and list(task.arena_of) == [0, 0, 1, 1]
    assert tuple(task.starts[0]) == tuple(task.arenas[0].start)
    assert 0 < np.hypot(*(task.starts[1, :2] - task.starts[0, :2])) <= 5 * np.sqrt(2)


def test_the_rollout_fitness_rewards_reaching_and_penalises_failing(task):
    fitness = RolloutFitness(task, sensors="groups", failure_penalty=20.0, navigator_kw=NAV)
    table = fitness.rollout(PAPER_INITIAL)
    costs = fitness(np.stack([PAPER_INITIAL, PAPER_TUNED]))
    assert costs.shape == (2,)
    reached = table["reached"].to_numpy() == 1
    expected = np.where(reached, 0.5 * table["path_ratio"] + 0.5 * table["time_s"] / (
        table["optimal_length_cm"] / 16.7), 20.0 + table["goal_distance_cm"] / table["optimal_length_cm"]).mean()
    assert costs[0] == pytest.approx(expected, rel=1e-12)
    per_robot = episode_costs(table, 20.0)
    assert reached.any() and (~reached).any()  # this task has both
    assert (per_robot[reached] < 5).all() and (per_robot[~reached] >= 20).all()


def test_crmse_is_the_papers_equations_21_and_22(task):
    fitness = CrmseFitness(task, sensors="groups", navigator_kw=NAV)
    v_r, v_l = Navigator(PAPER_INITIAL, **NAV)(fitness.obs)
    by_hand = (0.5 * np.mean((fitness.labels[:, 0] - v_r) ** 2) + 0.5 * np.mean((fitness.labels[:, 1] - v_l) ** 2)) / 4
    assert fitness(PAPER_INITIAL)[0] == pytest.approx(by_hand, rel=1e-12)
    n = fitness.labels.shape[0]
    fitness.aggregate(PAPER_INITIAL)  # DAgger: the states the candidate visits join the expert's
    assert fitness.labels.shape[0] > n


def test_the_cache_key_changes_with_what_changes_the_result(task):
    key = tuning.tune_key(optimiser(), NAV, "groups", 0, task)
    assert key == tuning.tune_key(optimiser(), NAV, "groups", 0, task)
    assert key != tuning.tune_key(optimiser(), NAV, "groups", 1, task)
    assert key != tuning.tune_key(optimiser(pop_size=5), NAV, "groups", 0, task)
    assert key != tuning.tune_key(optimiser(), NAV, "narrow", 0, task)
    assert key != tuning.tune_key(optimiser(), {**NAV, "gain_per_rad": 3.0}, "groups", 0, task)
    assert key != tuning.tune_key(optimiser(), NAV, "groups", 0, tuning.training_task({**TRAINING, "sparse": 2}, 0))


@pytest.mark.parametrize("name", tuning.TUNERS)
def test_every_tuner_spends_its_budget_from_the_untuned_controller(task, name):
    opt = optimiser(name=name)
    result = tuning.tune(opt, NAV, "groups", task, tuning.validation_task(TRAINING, 0))
    assert result.evaluations == pytest.approx(4 * 3, abs=4 if name == "cmaes" else 0)
    lower, upper = tuning.bounds(opt)
    assert (result.theta >= lower - 1e-9).all() and (result.theta <= upper + 1e-9).all()
    untuned = RolloutFitness(task, sensors="groups", failure_penalty=20.0, navigator_kw=NAV)(
        np.clip(PAPER_INITIAL, lower, upper))[0]
    assert result.per_seed[0]["train_cost"] <= untuned + 1e-12  # seeded: never worse than where it started
    assert "validation_cost" in result.per_seed[0]


def test_several_seeds_pick_the_lowest_validation_cost(task):
    result = tuning.tune(optimiser(seeds=[0, 1]), NAV, "groups", task, tuning.validation_task(TRAINING, 0))
    costs = {e["seed"]: e["validation_cost"] for e in result.per_seed}
    assert result.seed == min(costs, key=costs.get)


@pytest.mark.parametrize("policy", [Faisal2013(), Cherroun2013()])
@pytest.mark.parametrize("name", ["ref23_empty", "ref23_four", "ref24_many"])
def test_the_re_implemented_baselines_reach_their_arenas(policy, name):
    arena = load_env(ENV_DIR / f"{name}.yaml")
    m = run_episode(policy, arena).metrics
    assert m["reached"] == 1 and m["collided"] == 0
