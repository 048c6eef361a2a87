"""The levels' one home: seeds fixed per level, held-out arenas apart from tuning's, a new level moves nothing."""

from __future__ import annotations

import dataclasses

import pytest
import yaml

import sim.benchmark as benchmark_module
from sim.benchmark import benchmark_arenas, pool, suite_arenas
from sim.levels import BENCHMARK_SIZE, LEVELS, TRAINING_SEED, VALIDATION_SEED, Level, name_seed


def env_seeds(suite_seed: int, n: int) -> set[int]:
    """generate_suite draws arena i of suite seed k from k * 100_003 + i."""
    return {suite_seed * 100_003 + i for i in range(n)}


def test_the_held_out_benchmark_is_disjoint_from_every_seed_tuning_may_use():
    held_out = set().union(*(env_seeds(lv.held_out_seed, BENCHMARK_SIZE) for lv in LEVELS.values()))
    assert len(held_out) == len(LEVELS) * BENCHMARK_SIZE
    most = 1000  # more arenas than any budget trains on
    for job_seed in (0, 1, 2, 17, 999, 123_456):
        for base in (TRAINING_SEED, VALIDATION_SEED):
            for lv in LEVELS.values():
                assert not held_out & env_seeds(base + lv.pool_offset + job_seed, most)
    own_suites = [lv.suite_seed for lv in LEVELS.values() if lv.suite_seed is not None]
    assert own_suites == [1, 2]  # sparse's and dense's, as the results in the docs were measured
    assert not held_out & set().union(*(env_seeds(k, most) for k in own_suites))
    first = benchmark_arenas("trap", 2)
    assert [a.name for a in first] == [f"trap_{104 * 100_003 + i}" for i in range(2)]
    with pytest.raises(ValueError, match="1..200 arenas"):
        benchmark_arenas("trap", 201)
    with pytest.raises(
        ValueError,
        match="level must be one of sparse, dense, cluttered, trap, moving, narrow, office, crowd, got 'maze'",
    ):
        benchmark_arenas("maze", 2)


def test_todays_levels_keep_their_seeds():
    """The seeds the leaderboard was measured on: once enumerate(sorted(levels)), now fixed on each level."""
    assert {name: lv.held_out_seed for name, lv in LEVELS.items()} == {
        "cluttered": 100,
        "dense": 101,
        "moving": 102,
        "sparse": 103,
        "trap": 104,
        "narrow": 8842,  # derived from the names (the harder levels came later)
        "office": 5866,
        "crowd": 6962,
    }
    assert [lv.pool_offset for lv in LEVELS.values()] == [0, 500, 1000, 1500, 2000, 8500, 5500, 6000]
    assert [a.name for a in suite_arenas("dense", 2)] == [f"dense_{2 * 100_003 + i}" for i in range(2)]
    assert [a.name for a in pool("cluttered", 1, TRAINING_SEED, 3)] == [f"cluttered_{11_003 * 100_003}"]


def test_adding_a_level_leaves_every_other_levels_arenas_unchanged(monkeypatch):
    before = {name: benchmark_arenas(name, 2) for name in LEVELS}
    pools = {name: pool(name, 2, TRAINING_SEED, 0) for name in LEVELS}
    # a new level, first in the alphabet (where enumerate(sorted(...)) would have re-seeded every other)
    new = Level("aisles", (14, 18), side=(10.0, 20.0))
    monkeypatch.setitem(LEVELS, new.name, new)
    monkeypatch.setattr(benchmark_module, "_HELD_OUT", {})
    assert new.held_out_seed == 1000 + name_seed("aisles") % 9000
    assert new.held_out_seed not in {lv.held_out_seed for name, lv in LEVELS.items() if name != "aisles"}
    assert 2500 <= new.pool_offset <= 9500
    assert [a.name for a in benchmark_arenas("aisles", 2)] == [
        f"aisles_{new.held_out_seed * 100_003 + i}" for i in range(2)
    ]
    for name, arenas in before.items():
        assert benchmark_arenas(name, 2) == arenas, name
        assert pool(name, 2, TRAINING_SEED, 0) == pools[name], name


def test_a_derived_seed_depends_on_the_name_alone():
    a, b = Level("aisles", (1, 2)), Level("aisles", (5, 9), cup=True)
    assert (a.held_out_seed, a.pool_offset) == (b.held_out_seed, b.pool_offset)
    assert Level("rooms", (1, 2)).held_out_seed != a.held_out_seed


def test_the_benchmark_experiment_sweeps_every_level_in_order():
    from pipeline.arenas import CONF_DIR
    from pipeline.config import TrainingConf

    experiment = yaml.safe_load((CONF_DIR / "experiment" / "benchmark.yaml").read_text())
    swept = experiment["hydra"]["sweeper"]["params"]["suite.level"]
    assert swept.split(",") == list(LEVELS)
    fields = {f.name for f in dataclasses.fields(TrainingConf)}
    assert all(name in fields and f"validation_{name}" in fields for name in LEVELS)
