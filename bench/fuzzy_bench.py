"""Throughput of the T1-SFLS engine against scikit-fuzzy, measured in one run.

    python bench/fuzzy_bench.py [--repeats 5]

Prints evaluations per second (median of the repeats) for: skfuzzy.control
with one compute() per input and with array inputs; this engine for one input
(latency, the lean ``evaluate_one`` path); and batched at P x N = 1 x 10,000,
50 x 200 and 50 x 2,000, in both defuzzification modes; and the general engine
(``fuzzy.system``) on the same T1-SFLS and on the fusion navigator's 4-input
Sugeno system.  One core: the kernels are serial.  Ratios are against skfuzzy
one input at a time.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
import warnings

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from fuzzy import LOWER, PAPER_TUNED, UPPER, compile_controller, skfuzzy_twin  # noqa: E402


def median_rate(fn, n_evals: int, repeats: int, min_sample_s: float = 0.2) -> float:
    """Median evaluations per second; each sample repeats ``fn`` for >= min_sample_s."""
    start = time.perf_counter()
    fn()  # warm-up (numba compilation is cached on disk after the first run)
    calls = max(1, int(min_sample_s / max(time.perf_counter() - start, 1e-9)))
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        rates.append(calls * n_evals / (time.perf_counter() - start))
    return float(np.median(rates))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    warnings.filterwarnings("ignore")
    rng = np.random.default_rng(0)
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"python {platform.python_version()}, numpy {np.__version__}; median of {args.repeats} repeats\n"
    )
    rows = []
    twin = skfuzzy_twin(PAPER_TUNED)
    x_sk = rng.uniform(20, 150, (20, 3))
    sk_one = median_rate(lambda: twin(x_sk, one_at_a_time=True), len(x_sk), args.repeats)
    rows.append(("skfuzzy.control, one compute() per input", "centroid", "1 x 20", sk_one))
    x_sk_arr = rng.uniform(20, 150, (200, 3))
    rows.append(
        (
            "skfuzzy.control, array inputs",
            "centroid",
            "1 x 200",
            median_rate(lambda: twin(x_sk_arr), len(x_sk_arr), args.repeats),
        )
    )
    for defuzz in ("weighted_average", "centroid"):
        ctrl = compile_controller(PAPER_TUNED, defuzz=defuzz)
        inputs = [tuple(v) for v in rng.uniform(20, 150, (2_000, 3))]

        def one_at_a_time():
            for d_f, d_l, d_r in inputs:
                ctrl.evaluate_one(d_f, d_l, d_r)

        rows.append(
            (
                "this engine, one input (evaluate_one)",
                defuzz,
                "1 x 1",
                median_rate(one_at_a_time, len(inputs), args.repeats),
            )
        )
        for p, n in ((1, 10_000), (50, 200), (50, 2_000)):
            thetas = LOWER + rng.random((p, 30)) * (UPPER - LOWER)
            batch = compile_controller(thetas, defuzz=defuzz)
            x = rng.uniform(20, 150, (p, n, 3))
            rows.append(
                ("this engine, batched", defuzz, f"{p} x {n}", median_rate(lambda: batch(x), p * n, args.repeats))
            )
    from fuzzy.system import t1sfls

    for defuzz in ("weighted_average", "centroid"):
        system = t1sfls(defuzz=defuzz)
        for p, n in ((1, 10_000), (50, 2_000)):
            tables = system.tables(LOWER + rng.random((p, 30)) * (UPPER - LOWER))
            x = rng.uniform(20, 150, (p, n, 3))
            rows.append(
                ("general engine, T1-SFLS", defuzz, f"{p} x {n}", median_rate(lambda: tables(x), p * n, args.repeats))
            )
    from sim.policies.fusion import fusion_system

    system, theta = fusion_system()
    tables = system.tables(theta)
    x = np.stack([rng.uniform(v.low, v.high, 10_000) for v in system.inputs], axis=1)
    rows.append(
        (
            "general engine, fusion (4 in, 9 rules, Sugeno)",
            "weighted_average",
            "1 x 10000",
            median_rate(lambda: tables(x), len(x), args.repeats),
        )
    )
    print(f"{'what':48s} {'defuzz':17s} {'P x N':>10s} {'evals/s':>14s} {'x skfuzzy':>10s} {'us/eval':>9s}")
    for what, defuzz, shape, rate in rows:
        print(f"{what:48s} {defuzz:17s} {shape:>10s} {rate:14,.0f} {rate / sk_one:10.0f} {1e6 / rate:9.3f}")


if __name__ == "__main__":
    main()
