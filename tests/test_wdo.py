"""Wind Driven Optimization: held to a loop-by-loop transcription of the reference."""

import numpy as np
import pytest

import wdo
from wdo import WindDrivenOptimizer, minimize
from wdo.benchmarks import FUNCTIONS


def transcription(fun, lower, upper, *, pop_size, n_iter, seed, RT=3.0, g=0.2, alp=0.4, c=0.4, max_v=0.3):
    """``wdo_matlab_03.m`` written out plainly: one parcel and one dimension at a
    time, with the random draws taken in the optimizer's documented order."""
    rng = np.random.default_rng(seed)
    npar = len(lower)
    pos = rng.uniform(-1.0, 1.0, (pop_size, npar))
    vel = max_v * rng.uniform(-1.0, 1.0, (pop_size, npar))

    def evaluate(positions):
        real = np.empty_like(positions)
        for k in range(pop_size):
            for d in range(npar):
                real[k, d] = (upper[d] - lower[d]) * ((positions[k, d] + 1.0) / 2.0) + lower[d]
        return fun(real)

    pres = evaluate(pos)
    indx = int(np.argmin(pres))
    globalpres, globalpos = pres[indx], pos[indx].copy()
    rank_ind = np.argsort(pres, kind="stable")
    pos = pos[rank_ind]
    for _ in range(n_iter):
        draws = rng.random((pop_size, npar))
        new_vel = np.empty_like(vel)
        for i in range(1, pop_size + 1):  # rank i, row i - 1
            a = np.argsort(draws[i - 1])  # the random permutation of the dimensions
            for d in range(npar):
                velot = vel[i - 1, a[d]]
                new_vel[i - 1, d] = (
                    (1 - alp) * vel[i - 1, d]
                    - g * pos[i - 1, d]
                    + abs(1 - 1 / i) * ((globalpos[d] - pos[i - 1, d]) * RT)
                    + c * velot / i
                )
        vel = new_vel
        for i in range(pop_size):
            for d in range(npar):
                vel[i, d] = min(max(vel[i, d], -max_v), max_v)
                pos[i, d] = min(max(pos[i, d] + vel[i, d], -1.0), 1.0)
        pres = evaluate(pos)
        indx = int(np.argmin(pres))
        minpres, minpos = pres[indx], pos[indx].copy()
        rank_ind = np.argsort(pres, kind="stable")
        pos, vel, pres = pos[rank_ind], vel[rank_ind], pres[rank_ind]
        if minpres < globalpres:
            globalpres, globalpos = minpres, minpos
    return pos, vel, globalpres, globalpos


@pytest.mark.parametrize("name", ["rastrigin", "rosenbrock", "schwefel"])
def test_equals_a_loop_by_loop_transcription(name):
    f = FUNCTIONS[name]
    lower, upper = f.bounds(7)
    want_pos, want_vel, want_best, want_gpos = transcription(f, lower, upper, pop_size=12, n_iter=10, seed=5)
    opt = WindDrivenOptimizer(lower, upper, pop_size=12, seed=5)
    for _ in range(11):
        opt.tell(f(opt.ask()))
    assert np.abs(opt.positions - want_pos).max() <= 1e-12
    assert np.abs(opt.velocities - want_vel).max() <= 1e-12
    assert opt.best_fun == pytest.approx(want_best, rel=1e-12)
    assert np.abs(opt.best_position - want_gpos).max() <= 1e-12


def test_the_best_parcel_feels_no_pull_toward_the_optimum():
    # with g = c = 0 and alpha = 1 only the RT term moves parcels; rank 1 has |1 - 1/1| = 0
    opt = WindDrivenOptimizer([-1.0] * 4, [1.0] * 4, pop_size=6, g=0, alpha=1.0, c=0, seed=2)
    opt.tell(FUNCTIONS["sphere"](opt.ask(), 0.3))
    before = opt.positions.copy()
    opt.ask()
    moved = np.abs(opt.positions - before).max(axis=1)
    assert moved[0] == 0.0
    assert (moved[1:] > 0).all()


def test_velocities_are_shuffled_per_parcel():
    # with only the Coriolis term, u' = c u_perm / i: each row is a permutation of its own old velocity
    opt = WindDrivenOptimizer([-1.0] * 6, [1.0] * 6, pop_size=5, g=0, alpha=1.0, c=0.4, RT=0, seed=9)
    opt.ask()
    opt.tell(np.arange(5.0))  # already in rank order
    u = opt.velocities.copy()
    opt.ask()
    rank = np.arange(1, 6)[:, None]
    new = opt.velocities * rank / 0.4
    assert np.allclose(np.sort(new, axis=1), np.sort(u, axis=1))
    assert not np.allclose(new, u)  # and it really is shuffled


def test_no_greedy_selection_every_parcel_moves():
    f = FUNCTIONS["sphere"]
    opt = WindDrivenOptimizer(*f.bounds(5), seed=1)
    opt.tell(f(opt.ask()))
    worse_count = 0
    for _ in range(30):
        before = opt.pressures.copy()
        opt.tell(f(opt.ask()))
        worse_count += int((opt.pressures[-1] > before[-1]))
    assert worse_count > 0  # the population can get worse: nothing keeps old parcels


def test_x0_rows_are_placed_and_the_rest_drawn_as_without_them():
    lower, upper = np.zeros(3), np.array([1.0, 2.0, 4.0])
    seeds = np.array([[0.0, 2.0, 4.0], [0.5, 0.5, 0.5]])
    with_x0 = WindDrivenOptimizer(lower, upper, seed=4, x0=seeds).ask()
    without = WindDrivenOptimizer(lower, upper, seed=4).ask()
    assert np.array_equal(with_x0[:2], seeds)
    assert np.array_equal(with_x0[2:], without[2:])
    with pytest.raises(ValueError, match="inside"):
        WindDrivenOptimizer(lower, upper, x0=[[2.0, 0, 0]])


def test_seeding_helps_where_the_optimum_is_on_a_bound():
    # optimum at the upper corner: gravity pulls toward the centre, a seeded parcel starts there
    f = lambda x: np.sum((x - 1.0) ** 2, axis=1)  # noqa: E731
    free = minimize(f, -np.ones(10), np.ones(10), max_iter=20, seed=0)
    seeded = minimize(f, -np.ones(10), np.ones(10), max_iter=20, seed=0, x0=np.ones((1, 10)))
    assert seeded.fun == 0.0 and free.fun > 0.0


def test_non_finite_pressures_rank_last_and_never_win():
    calls = {"n": 0}

    def fun(x):
        calls["n"] += 1
        p = np.sum(x * x, axis=1)
        p[::3] = np.nan
        p[1] = -np.inf
        return p

    res = minimize(fun, [-1.0] * 3, [1.0] * 3, pop_size=9, max_iter=5, seed=0)
    assert np.isfinite(res.fun) and np.isfinite(res.history).all()
    assert res.n_nonfinite == calls["n"] * 4  # rows 0, 3, 6 and 1
    opt = WindDrivenOptimizer([-1.0] * 3, [1.0] * 3, pop_size=4, seed=0)
    opt.ask()
    opt.tell([np.nan, 2.0, np.inf, 1.0])
    assert opt.best_fun == 1.0 and np.isinf(opt.pressures[-2:]).all()


def test_result_fields_and_callback_stop():
    seen = []

    def callback(state):
        seen.append(state.iteration)
        return state.iteration == 7

    f = FUNCTIONS["sphere"]
    res = minimize(f, *f.bounds(4), max_iter=50, seed=3, callback=callback, keep_population=True)
    assert seen == list(range(8))
    assert res.nit == 7 and res.nfev == 20 * 8 and len(res.history) == 8
    assert "callback" in res.message and res.success
    assert (np.diff(res.history) <= 0).all() and res.history[-1] == res.fun
    assert len(res.population) == 8 and res.population[0][0].shape == (20, 4)
    assert f(res.x[None])[0] == pytest.approx(res.fun)
    full = minimize(f, *f.bounds(4), max_iter=50, seed=3)
    assert full.nit == 50 and "max_iter" in full.message and full.elapsed_s > 0


def test_same_seed_same_bits():
    f = FUNCTIONS["ackley"]
    a = minimize(f, *f.bounds(6), max_iter=40, seed=11)
    b = minimize(f, *f.bounds(6), max_iter=40, seed=11)
    assert np.array_equal(a.history, b.history) and np.array_equal(a.x, b.x)


@pytest.mark.parametrize("stop_at", [10, 13])
def test_resume_is_bit_identical(tmp_path, stop_at):
    f = FUNCTIONS["rastrigin"]
    lower, upper = f.bounds(8)
    full = minimize(f, lower, upper, max_iter=40, seed=21)
    path = tmp_path / "wdo.npz"
    part = minimize(
        f,
        lower,
        upper,
        max_iter=40,
        seed=21,
        checkpoint=path,
        checkpoint_every=5,
        callback=lambda s: s.iteration == stop_at,
    )
    assert part.nit == stop_at and path.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".wdo-")]  # nothing half-written left
    resumed = minimize(f, lower, upper, max_iter=40, seed=None, resume_from=path)
    assert np.array_equal(resumed.history, full.history)
    assert np.array_equal(resumed.x, full.x) and resumed.fun == full.fun
    assert resumed.nfev == full.nfev and resumed.nit == 40


def test_periodic_checkpoint_resumes_too(tmp_path):
    f = FUNCTIONS["griewank"]
    lower, upper = f.bounds(5)
    path = tmp_path / "ck.npz"
    full = minimize(f, lower, upper, max_iter=12, seed=2, checkpoint=path, checkpoint_every=5)
    state = wdo.load_state(path)
    assert int(state["iteration"]) == 12
    # rebuild the iteration-10 checkpoint by stopping there, then resume to 12
    minimize(
        f, lower, upper, max_iter=12, seed=2, checkpoint=path, checkpoint_every=5, callback=lambda s: s.iteration == 10
    )
    resumed = minimize(f, lower, upper, max_iter=12, resume_from=path)
    assert np.array_equal(resumed.history, full.history)
    with pytest.raises(ValueError, match="differ"):
        minimize(f, lower, upper, max_iter=12, resume_from=path, RT=2.0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"lower": [0.0, 1.0], "upper": [1.0, 1.0]}, "lower must be < upper.*dimension 1"),
        ({"lower": [0.0, 0.0], "upper": [1.0]}, "same length"),
        ({"pop_size": 1}, "pop_size"),
        ({"max_iter": 0}, "max_iter"),
        ({"RT": -1.0}, "RT"),
        ({"g": -0.1}, "g must"),
        ({"alpha": np.nan}, "alpha"),
        ({"c": -2}, "c must"),
        ({"u_max": 0.0}, "u_max"),
        ({"fun": lambda x: np.zeros(3)}, r"shape \(20,\)"),
    ],
)
def test_bad_arguments_are_named(kwargs, match):
    args = {"fun": lambda x: np.sum(x, axis=1), "lower": [0.0, 0.0], "upper": [1.0, 1.0], **kwargs}
    with pytest.raises(ValueError, match=match):
        minimize(args.pop("fun"), args.pop("lower"), args.pop("upper"), max_iter=args.pop("max_iter", 3), **args)


def test_ask_tell_order_is_enforced():
    opt = WindDrivenOptimizer([0.0], [1.0])
    with pytest.raises(RuntimeError, match="ask"):
        opt.tell(np.zeros(20))
    opt.ask()
    with pytest.raises(RuntimeError, match="tell"):
        opt.ask()


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_benchmark_optimum_is_at_the_shift(name, rng):
    f = FUNCTIONS[name]
    shift = rng.uniform(f.lower, f.upper, 6) * 0.5
    assert f(shift[None], shift)[0] == pytest.approx(0.0, abs=1e-6)
    others = shift + rng.normal(0, 0.1 * (f.upper - f.lower), (50, 6))
    assert (f(others, shift) > 0).all()
    lo, hi = f.bounds(6)
    assert lo.shape == hi.shape == (6,)


def test_pymoo_adapter_equals_minimize():
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize as pymoo_minimize

    from wdo.pymoo_adapter import WDO

    f = FUNCTIONS["rastrigin"]

    class Rastrigin(Problem):
        def __init__(self):
            super().__init__(n_var=10, n_obj=1, xl=-5.12, xu=5.12)

        def _evaluate(self, x, out, *args, **kwargs):
            out["F"] = f(x)

    res = pymoo_minimize(Rastrigin(), WDO(), ("n_eval", 20 * 31), seed=3)
    ours = minimize(f, *f.bounds(10), max_iter=30, seed=np.random.default_rng(3))
    assert res.F[0] == ours.fun and np.array_equal(res.X, ours.x)


def test_quality_on_shifted_functions():
    """WDO with its defaults actually optimizes (the shift keeps gravity from helping)."""
    f = FUNCTIONS["sphere"]
    runs = [minimize(f, *f.bounds(10), max_iter=300, seed=s) for s in range(5)]
    start = np.median([r.history[0] for r in runs])
    assert np.median([r.fun for r in runs]) < 1e-3 * start
    r = FUNCTIONS["rastrigin"]
    start = [minimize(r, *r.bounds(30), max_iter=1, seed=s).history[0] for s in range(5)]
    end = [minimize(r, *r.bounds(30), max_iter=200, seed=s).fun for s in range(5)]
    assert np.median(end) < 0.5 * np.median(start)
