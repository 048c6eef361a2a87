"""Throughput of the fuzzy engines against scikit-fuzzy and PyIT2FLS, measured in one run.

    python bench/fuzzy_bench.py [--repeats 5]

Prints evaluations per second (median of the repeats) for: skfuzzy.control
with one compute() per input and with array inputs; this engine for one input
(latency, the lean ``evaluate_one`` path); and batched at P x N = 1 x 10,000,
50 x 200 and 50 x 2,000, in both defuzzification modes; and the general engine
(``fuzzy.system``) on the same T1-SFLS and on the fusion navigator's 4-input
Sugeno system; and the interval type-2 engine (``fuzzy.type2``) on the paper's
rule base with a footprint, in both type reductions, beside PyIT2FLS one input
at a time.  One core: the kernels are serial.  Ratios are against skfuzzy one
input at a time.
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
    rows += type2_rows(rng, args.repeats)
    print(f"{'what':48s} {'defuzz':17s} {'P x N':>10s} {'evals/s':>14s} {'x skfuzzy':>10s} {'us/eval':>9s}")
    for what, defuzz, shape, rate in rows:
        print(f"{what:48s} {defuzz:17s} {shape:>10s} {rate:14,.0f} {rate / sk_one:10.0f} {1e6 / rate:9.3f}")


def type2_rows(rng, repeats: int) -> list[tuple]:
    """The paper's rule base as an interval type-2 system (``fuzzy.it2sfls``: its bells with a footprint of
    0.2), batched, in both type reductions; and PyIT2FLS's IT2TSK on the same system, one input at a time."""
    from fuzzy import it2sfls, it2sfls_theta

    rows = []
    theta = it2sfls_theta(PAPER_TUNED, 0.2)
    reference = pyit2fls_twin(theta)
    x_ref = rng.uniform(20, 150, (50, 3))
    rows.append(
        (
            "PyIT2FLS IT2TSK, KM, one input",
            "karnik_mendel",
            "1 x 50",
            median_rate(lambda: reference(x_ref), 50, repeats),
        )
    )
    for reduction in ("karnik_mendel", "nie_tan"):
        system = it2sfls(type_reduction=reduction)
        for p, n in ((1, 10_000), (50, 2_000)):
            thetas = it2sfls_theta(LOWER + rng.random((p, 30)) * (UPPER - LOWER), rng.uniform(0.0, 0.5, (p, 6)))
            tables = system.tables(thetas)
            x = rng.uniform(20, 150, (p, n, 3))
            rows.append(
                (
                    "type-2 engine, IT2-SFLS, batched",
                    reduction,
                    f"{p} x {n}",
                    median_rate(lambda: tables(x), p * n, repeats),
                )
            )
    return rows


def pyit2fls_twin(theta):
    """PyIT2FLS's IT2TSK of ``fuzzy.it2sfls`` with parameters ``theta`` (28,): a function of inputs (N, 3)."""
    import pyit2fls as P

    from fuzzy import it2sfls

    system = it2sfls()
    domain = np.linspace(20, 150, 101)
    sets = [
        P.IT2FS(domain, P.gbell_mf, [a * (1 + f), b, c, 1.0], P.gbell_mf, [a * (1 - f), b, c, 1.0])
        for a, b, c, f in theta[:24].reshape(6, 4)
    ]
    centres = theta[24:].reshape(2, 2)
    tsk = P.IT2TSK(P.min_t_norm, P.max_s_norm)
    names = [v.name for v in system.inputs]
    for name in names + [v.name for v in system.outputs]:
        (tsk.add_input_variable if name in names else tsk.add_output_variable)(name)
    zero = dict.fromkeys(names, 0.0)
    for terms, (right, left) in zip(system.antecedents, system.consequents):
        tsk.add_rule(
            [(name, sets[2 * v + t]) for v, (name, t) in enumerate(zip(names, terms))],
            [("m_r", {"const": centres[0, right], **zero}), ("m_l", {"const": centres[1, left], **zero})],
        )
    tsk.algorithm = P.KM_algorithm
    return lambda x: [tsk.evaluate(dict(zip(names, row))) for row in x]


if __name__ == "__main__":
    main()
