"""wdo.budget: any pymoo algorithm spends exactly its budget, and a run replayed from its log ends the same."""

from __future__ import annotations

import numpy as np
import pytest
from pymoo.algorithms.soo.nonconvex.cmaes import CMAES

from wdo.benchmarks import FUNCTIONS
from wdo.budget import EvaluationLog, run_budgeted
from wdo.pymoo_adapter import WDO

LOWER, UPPER = np.full(5, -5.12), np.full(5, 5.12)


def counted(spent):
    def fun(x):
        spent.append(len(x))
        return FUNCTIONS["rastrigin"].fun(x - 1.0)

    return fun


@pytest.mark.parametrize("make", [lambda: WDO(pop_size=8), lambda: CMAES(x0=np.zeros(5), popsize=8)])
def test_every_algorithm_spends_exactly_the_budget(make):
    spent = []
    x, cost, history, n = run_budgeted(counted(spent), make(), 50, LOWER, UPPER, seed=3)
    assert n == sum(spent) == 50  # CMA-ES's last generation would overshoot: its extra candidates cost +inf
    assert cost == pytest.approx(float(counted([])(x[None])[0])) and history[-1] == cost
    assert all(later <= earlier for earlier, later in zip(history, history[1:]))


def test_a_run_replayed_from_its_log_evaluates_nothing_and_ends_the_same(tmp_path):
    path = tmp_path / "log.npz"
    first = run_budgeted(counted([]), WDO(pop_size=8), 80, LOWER, UPPER, seed=1, log=EvaluationLog(path))
    assert path.exists()

    def refuse(x):
        raise AssertionError("a replayed batch was evaluated again")

    again = run_budgeted(refuse, WDO(pop_size=8), 80, LOWER, UPPER, seed=1, log=EvaluationLog(path))
    assert np.array_equal(first[0], again[0]) and first[1:] == again[1:]
    with pytest.raises(RuntimeError, match="other candidates"):
        run_budgeted(refuse, WDO(pop_size=8), 80, LOWER, UPPER, seed=2, log=EvaluationLog(path))


def test_a_log_stopped_halfway_resumes_bit_identical(tmp_path):
    whole = run_budgeted(counted([]), WDO(pop_size=8), 80, LOWER, UPPER, seed=1)
    log = EvaluationLog(tmp_path / "log.npz")
    spent = []
    with pytest.raises(KeyboardInterrupt):

        def stop_after_four_batches(x):
            if len(spent) == 4:
                raise KeyboardInterrupt
            return counted(spent)(x)

        run_budgeted(stop_after_four_batches, WDO(pop_size=8), 80, LOWER, UPPER, seed=1, log=log, save_every=2)
    saved = len(EvaluationLog(tmp_path / "log.npz").xs)
    assert 0 < saved < 10  # a checkpoint of the batches before the stop
    spent.clear()
    resumed = run_budgeted(counted(spent), WDO(pop_size=8), 80, LOWER, UPPER, seed=1, log=EvaluationLog(log.path))
    assert np.array_equal(whole[0], resumed[0]) and whole[1:] == resumed[1:]
    assert sum(spent) == 80 - 8 * saved  # only the batches after the checkpoint evaluated again
