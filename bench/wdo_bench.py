"""WDO speed and quality, measured in one run.

    python bench/wdo_bench.py [--seeds 10] [--repeats 5] [--quick]

1. Wall time of one run (population 20, 500 iterations, 30-D Rastrigin with
   its optimum moved to x = 2) of ``wdo.minimize`` against bare transcriptions
   of the reference measured in the same run: the MATLAB code line by line
   (a loop over parcels, row operations) and the same loop fully vectorized
   with no ask/tell object, checks or history.  Target: minimize <= 1.2x the
   bare vectorized one.
2. Quality with the defaults: the median best pressure over 20 seeds of
   30-D Rastrigin, optimum at the origin and moved to x = 2.
3. WDO against pymoo's PSO, GA, DE and CMA-ES (their defaults) at an equal
   budget of 10,000 evaluations on five shifted 30-D functions, 10 seeds
   each: median and [min, max] of the best pressure.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

import wdo
from wdo.benchmarks import FUNCTIONS

DIM, POP, ITERS = 30, 20, 500


def _ranked(fun, lower, upper, pos, vel):
    """The parcels scored and sorted best first (both transcriptions alike): pos, vel, best pressure, its pos."""
    pres = fun((upper - lower) * ((pos + 1) / 2) + lower)
    indx = np.argmin(pres)
    order = np.argsort(pres, kind="stable")
    return pos[order], vel[order], pres[indx], pos[indx].copy()


def matlab_transcription(fun, lower, upper, seed, pop=POP, iters=ITERS, RT=3.0, g=0.2, alp=0.4, c=0.4, max_v=0.3):
    """wdo_matlab_03.m line by line (loop over parcels, row operations)."""
    rng = np.random.default_rng(seed)
    npar = len(lower)
    pos = rng.uniform(-1, 1, (pop, npar))
    vel = max_v * rng.uniform(-1, 1, (pop, npar))
    pos, _, globalpres, globalpos = _ranked(fun, lower, upper, pos, vel)  # the reference sorts pos only here
    for _ in range(iters):
        draws = rng.random((pop, npar))
        for i in range(1, pop + 1):
            a = np.argsort(draws[i - 1])
            velot = vel[i - 1, a]
            vel[i - 1] = (
                (1 - alp) * vel[i - 1]
                - g * pos[i - 1]
                + abs(1 - 1 / i) * ((globalpos - pos[i - 1]) * RT)
                + c * velot / i
            )
        vel = np.clip(vel, -max_v, max_v)
        pos, vel, minpres, minpos = _ranked(fun, lower, upper, np.clip(pos + vel, -1, 1), vel)
        if minpres < globalpres:
            globalpres, globalpos = minpres, minpos
    return globalpres


def bare_vectorized(fun, lower, upper, seed, pop=POP, iters=ITERS, RT=3.0, g=0.2, alp=0.4, c=0.4, max_v=0.3):
    """The same, vectorized over parcels, with nothing else."""
    rng = np.random.default_rng(seed)
    npar = len(lower)
    pos = rng.uniform(-1, 1, (pop, npar))
    vel = max_v * rng.uniform(-1, 1, (pop, npar))
    pos, _, globalpres, globalpos = _ranked(fun, lower, upper, pos, vel)  # the reference sorts pos only here
    rank = np.arange(1, pop + 1)[:, None]
    for _ in range(iters):
        perm = np.argsort(rng.random((pop, npar)), axis=1)
        velot = np.take_along_axis(vel, perm, axis=1)
        vel = (1 - alp) * vel - g * pos + np.abs(1 - 1 / rank) * ((globalpos - pos) * RT) + c * velot / rank
        vel = np.clip(vel, -max_v, max_v)
        pos, vel, minpres, minpos = _ranked(fun, lower, upper, np.clip(pos + vel, -1, 1), vel)
        if minpres < globalpres:
            globalpres, globalpos = minpres, minpos
    return globalpres


def timed(fn, repeats):
    times, value = [], None
    for r in range(repeats):
        start = time.perf_counter()
        value = fn(r)
        times.append(time.perf_counter() - start)
    return float(np.median(times)), value


def speed(repeats):
    f = FUNCTIONS["rastrigin"]
    lower, upper = f.bounds(DIM)
    fun = lambda x: f(x, 2.0)  # noqa: E731
    t_min, v_min = timed(lambda s: wdo.minimize(fun, lower, upper, max_iter=ITERS, seed=s).fun, repeats)
    t_mat, v_mat = timed(lambda s: matlab_transcription(fun, lower, upper, s), repeats)
    t_vec, v_vec = timed(lambda s: bare_vectorized(fun, lower, upper, s), repeats)
    assert v_min == v_mat == v_vec, "the three implementations must agree"
    print(f"1. one run, {POP} x {ITERS}, {DIM}-D Rastrigin shifted to 2 (median of {repeats}; identical results)")
    print(f"   wdo.minimize                     {t_min * 1e3:8.1f} ms")
    print(f"   bare vectorized transcription    {t_vec * 1e3:8.1f} ms   minimize / bare = {t_min / t_vec:.2f}x")
    print(f"   MATLAB-style loop transcription  {t_mat * 1e3:8.1f} ms   minimize / loop = {t_min / t_mat:.2f}x\n")


def quality(seeds):
    f = FUNCTIONS["rastrigin"]
    lower, upper = f.bounds(DIM)
    print(f"2. quality, defaults, {POP} x {ITERS}, {DIM}-D Rastrigin on [-5.12, 5.12], {seeds} seeds")
    for shift in (0.0, 2.0):
        vals = [wdo.minimize(lambda x: f(x, shift), lower, upper, max_iter=ITERS, seed=s).fun for s in range(seeds)]
        print(
            f"   optimum at {shift:g}: median {np.median(vals):7.2f}   [min {np.min(vals):.2f}, max {np.max(vals):.2f}]"
        )
    print()


def comparison(seeds, budget):
    from pymoo.algorithms.soo.nonconvex.cmaes import CMAES
    from pymoo.algorithms.soo.nonconvex.de import DE
    from pymoo.algorithms.soo.nonconvex.ga import GA
    from pymoo.algorithms.soo.nonconvex.pso import PSO
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize as pymoo_minimize

    from wdo.pymoo_adapter import WDO

    class Shifted(Problem):
        def __init__(self, f):
            super().__init__(n_var=DIM, n_obj=1, xl=f.lower, xu=f.upper)
            self.f = f

        def _evaluate(self, x, out, *args, **kwargs):
            out["F"] = self.f(x)

    algorithms = {"WDO": lambda: WDO(pop_size=POP), "PSO": PSO, "GA": GA, "DE": DE, "CMA-ES": CMAES}
    names = ["sphere", "rastrigin", "rosenbrock", "ackley", "griewank"]
    print(
        f"3. best pressure at {budget:,} evaluations, {DIM}-D, optimum shifted off the centre, "
        f"{seeds} seeds: median [min, max]"
    )
    print(f"   {'function':11s} (shift) " + "".join(f"{a:>27s}" for a in algorithms))
    for name in names:
        f = FUNCTIONS[name]
        cells = []
        for make in algorithms.values():
            vals = []
            for s in range(seeds):
                res = pymoo_minimize(Shifted(f), make(), ("n_eval", budget), seed=s, verbose=False)
                vals.append(float(np.min(res.F)))
            cells.append(f"{np.median(vals):9.3g} [{np.min(vals):.2g}, {np.max(vals):.2g}]")
        print(f"   {name:11s} ({f.default_shift:>5g}) " + "".join(f"{c:>27s}" for c in cells))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="2 seeds and a 2,000-evaluation budget")
    args = parser.parse_args()
    warnings.filterwarnings("ignore")
    speed(args.repeats)
    quality(5 if args.quick else 20)
    comparison(2 if args.quick else args.seeds, 2_000 if args.quick else POP * ITERS)


if __name__ == "__main__":
    main()
