"""optimiser=pygmo and optimiser=niapy: any of their algorithms at the lab's exact budget, from the untuned start,
reproducible, resumable from the evaluation log, and clear errors."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.errors import ConfigError
from pipeline.optimisers import NiaPy, Pygmo
from wdo.budget import EvaluationLog

pytest.importorskip("pygmo")
pytest.importorskip("niapy")

LOWER, UPPER = np.full(4, -5.0), np.full(4, 5.0)
X0 = np.full(4, 2.0)
TUNERS = [
    Pygmo(name="gaco"),
    Pygmo(name="simulated_annealing"),
    Pygmo(name="ihs"),
    Pygmo(name="sade"),
    NiaPy(name="CuckooSearch"),
    NiaPy(name="ArtificialBeeColonyAlgorithm"),
]


def sphere(batches):
    def fun(x):
        batches.append(np.array(x))
        return ((x - 1.0) ** 2).sum(axis=1)

    return fun


@pytest.mark.parametrize("tuner", TUNERS, ids=lambda t: t.name)
def test_every_algorithm_spends_the_budget_from_the_start_and_reproduces(tuner):
    batches, ticks = [], []
    x, cost, history, n = tuner.run(sphere(batches), 160, 8, X0, LOWER, UPPER, seed=4, on_iteration=ticks.append)
    assert n == sum(len(b) for b in batches) == 160
    first = np.concatenate(batches)[:9]  # the first population (NiaPy may move its first member there after the draw)
    assert (first == X0).all(axis=1).any()
    assert len(history) == len(ticks) == 20 and history[-1] == cost  # a point per population's worth
    assert all(later <= earlier for earlier, later in zip(history, history[1:]))
    assert cost < float(((X0 - 1.0) ** 2).sum()) and cost == pytest.approx(((x - 1.0) ** 2).sum())
    again = tuner.run(sphere([]), 160, 8, X0, LOWER, UPPER, seed=4)
    assert np.array_equal(again[0], x) and again[1] == cost


def test_gaco_evaluates_its_populations_in_batches():
    batches = []
    Pygmo(name="gaco").run(sphere(batches), 80, 8, X0, LOWER, UPPER, seed=1)
    assert {len(b) for b in batches} == {8}


@pytest.mark.parametrize("tuner", [Pygmo(name="sade"), NiaPy(name="CuckooSearch")], ids=lambda t: t.name)
def test_a_run_stopped_halfway_resumes_from_its_log_bit_identical(tuner, tmp_path):
    whole = tuner.run(sphere([]), 120, 8, X0, LOWER, UPPER, seed=2)
    batches = []

    def stop_at_the_fiftieth(x):
        if sum(len(b) for b in batches) >= 50:
            raise KeyboardInterrupt
        return sphere(batches)(x)

    log = EvaluationLog(tmp_path / "log.npz")
    with pytest.raises(KeyboardInterrupt):  # the fitness's own error, though pygmo wraps it
        tuner.run(stop_at_the_fiftieth, 120, 8, X0, LOWER, UPPER, seed=2, log=log, save_every=2)
    saved = sum(len(b) for b in EvaluationLog(log.path).costs)
    assert 0 < saved <= 50
    batches.clear()
    resumed = tuner.run(sphere(batches), 120, 8, X0, LOWER, UPPER, seed=2, log=EvaluationLog(log.path))
    assert np.array_equal(resumed[0], whole[0]) and resumed[1:] == whole[1:]
    assert sum(len(b) for b in batches) == 120 - saved


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: Pygmo(name="gacoo"), r"pygmo has no such single-objective algorithm \(close: gaco"),
        (lambda: Pygmo(name="nsga2"), "no such single-objective"),
        (lambda: NiaPy(name="Cuckoo"), r"close: CuckooSearch"),
        (lambda: Pygmo(name="gaco", settings={"kerr": 3}), r"bad settings \{'kerr': 3\}; it takes \[.*'ker'"),
        (lambda: NiaPy(name="CuckooSearch", settings={"p": 0.3}), r"no setting \['p'\]; it takes \['pa'\]"),
    ],
)
def test_bad_names_and_settings_fail_in_one_line(make, message):
    with pytest.raises(ConfigError, match=message):
        make()


def test_a_population_too_small_for_the_algorithm_is_named():
    with pytest.raises(ConfigError, match="name=sade, tuning.pop_size=5: .*at least 7"):
        Pygmo(name="sade").run(sphere([]), 40, 5, X0, LOWER, UPPER, seed=0)


def test_niapy_evaluates_the_start_first_when_its_population_is_an_array():
    batches = []
    NiaPy(name="CuckooSearch").run(sphere(batches), 40, 8, X0, LOWER, UPPER, seed=1)
    assert (batches[0] == X0).all()
