"""The report's type-2 section (``experiment=type2``): the T1-SFLS against the IT2-SFLS, hand-set and tuned, per
level and sensing condition.

Per level, backend and profile, from the newest suite run of each controller: its success on the same
held-out arenas with the 95 % Wilson interval, and for each pair (hand-set: ``it2sfls`` against ``t1sfls``;
tuned: ``it2_fwdo`` against ``fwdo``) the difference in success and an exact McNemar test on the arenas one
reaches and the other does not (two-sided binomial test of the discordant pairs), its p also
Holm-corrected over every comparison of the table.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from sim import wilson

from . import tracking
from .report_tuners import holm

PAIRS = {"hand-set": ("t1sfls", "it2sfls"), "tuned": ("fwdo", "it2_fwdo")}
CONDITIONS = ("ideal", "noise_2cm", "noise_5cm", "noise_10cm", "khepera_real")


def _mcnemar(first: np.ndarray, second: np.ndarray) -> float:
    """Two-sided exact McNemar p of two paired 0/1 outcome vectors (1.0 when they never differ)."""
    from scipy.stats import binomtest

    only_first, only_second = int((first & ~second).sum()), int((second & ~first).sum())
    n = only_first + only_second
    return 1.0 if n == 0 else float(binomtest(only_second, n, 0.5).pvalue)


def type2_table(suite: pd.DataFrame, uri: str, tmp: Path) -> pd.DataFrame | None:
    """One row per level, condition and pair (module docstring)."""
    suite = suite[suite["kind"] == "suite"]
    if suite.empty:
        return None
    reached = {}
    for _, r in suite.sort_values("start").iterrows():  # the newest of each cell wins
        table = pd.read_csv(tracking.download(uri, r["run_id"], "suite.csv", tmp / r["run_id"], root=r["artifact_uri"]))
        reached[(r["suite_level"], r["sim"], r["profile"], r["controller"])] = table["reached"].to_numpy() == 1
    rows = []
    for level, sim, profile in dict.fromkeys(key[:3] for key in reached):
        for pair, (t1, it2) in PAIRS.items():
            first, second = reached.get((level, sim, profile, t1)), reached.get((level, sim, profile, it2))
            if first is None or second is None or len(first) != len(second):
                continue
            row = {"level": level, "condition": profile if sim == "kinematic" else f"{sim} {profile}", "pair": pair}
            for name, outcome in (("t1", first), ("it2", second)):
                low, high = wilson(int(outcome.sum()), len(outcome))
                row |= {f"{name}_success": outcome.mean(), f"{name}_ci95": f"{low:.2f}..{high:.2f}"}
            p = _mcnemar(first, second)
            rows.append(row | {"arenas": len(first), "it2_minus_t1": second.mean() - first.mean(), "p_mcnemar": p})
    if not rows:
        return None
    frame = pd.DataFrame(rows)
    frame["p_holm"] = pd.Series(holm(dict(enumerate(frame["p_mcnemar"]))))  # over every comparison of the table
    frame["significant"] = np.where(frame["p_holm"] < 0.05, "yes", "no")
    order = {c: i for i, c in enumerate(CONDITIONS)}
    frame["order"] = frame["condition"].map(lambda c: order.get(c.split()[-1], math.inf))
    return frame.sort_values(["pair", "level", "order"]).drop(columns="order").reset_index(drop=True)


def type2_figure(frame: pd.DataFrame, out: Path) -> str:
    """``type2_success.png``: per pair, IT2's success minus T1's per level over the conditions."""
    from matplotlib.figure import Figure

    pairs = list(dict.fromkeys(frame["pair"]))
    fig = Figure(figsize=(6.5 * len(pairs), 4.2))
    for ax, pair in zip(np.atleast_1d(fig.subplots(1, len(pairs))), pairs):
        part = frame[frame["pair"] == pair]
        conditions = list(dict.fromkeys(part["condition"]))
        for k, (level, rows) in enumerate(part.groupby("level", sort=False)):
            x = [conditions.index(c) for c in rows["condition"]]
            ax.plot(x, rows["it2_minus_t1"], "o-", color=f"C{k}", label=level)
            sig = rows["significant"] == "yes"
            ax.plot(np.array(x)[sig], rows["it2_minus_t1"][sig], "o", color=f"C{k}", ms=11, mfc="none")
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_xticks(range(len(conditions)), conditions, rotation=20, fontsize=8)
        ax.set_ylabel("IT2 success - T1 success (ringed: Holm-corrected p < 0.05)")
        ax.set_title(pair)
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "type2_success.png", dpi=100)
    return "type2_success.png"
