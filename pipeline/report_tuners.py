"""The report's tuners section (``experiment=tuners``): every tuner's final cost and held-out success over its
seeds, with intervals and a rank test against WDO, and its convergence with the spread over seeds.

Per controller and tuner, from the newest tuning run of the sweep: each seed's final training cost and its
winner's validation cost and success (``tune_seed{s}_*``), and each seed's best training cost after every
population's worth of evaluations (the metric history ``tune_seed{s}_best_cost``).  The intervals: a t
interval of the mean training cost over seeds, and the Wilson interval of the success over every seed's
validation pairs pooled.  The test: Mann-Whitney U, two-sided, of each tuner's validation costs against WDO's
(seeds independent: each tuner draws its own numbers), p Holm-corrected over the tuners of a controller.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from sim import wilson

REFERENCE = "wdo"  # the tuner the others are tested against
ALPHA = 0.05


def _seeds(row: pd.Series) -> list[int]:
    return sorted(
        int(k[len("tune_seed") : -len("_train_cost")])
        for k in row.index
        if k.startswith("tune_seed") and k.endswith("_train_cost") and not pd.isna(row[k])
    )


def _values(row: pd.Series, seeds, name: str) -> np.ndarray:
    return np.array([row.get(f"tune_seed{s}_{name}", np.nan) for s in seeds], dtype=float)


def _mean_interval(values: np.ndarray) -> tuple[float, float, float]:
    from scipy import stats

    values = values[np.isfinite(values)]
    if values.size < 2:
        return (float(values.mean()) if values.size else math.nan), math.nan, math.nan
    half = stats.t.ppf(0.975, values.size - 1) * values.std(ddof=1) / math.sqrt(values.size)
    return float(values.mean()), float(values.mean() - half), float(values.mean() + half)


def holm(p_values: dict) -> dict:
    """Holm's step-down correction of the p values (name -> p)."""
    ordered = sorted(p_values.items(), key=lambda item: item[1])
    adjusted, running = {}, 0.0
    for rank, (name, p) in enumerate(ordered):
        running = max(running, min(1.0, (len(ordered) - rank) * p))
        adjusted[name] = running
    return adjusted


def tuners_table(tuning: pd.DataFrame) -> pd.DataFrame | None:
    """One row per controller and tuner (the newest tuning of each), as the module docstring describes."""
    from scipy.stats import mannwhitneyu

    tuning = tuning[tuning["kind"] == "tuning"]
    if tuning.empty:
        return None
    rows, validation = [], {}
    for (controller, tuner), group in tuning.sort_values("start").groupby(["controller", "tuner"], sort=False):
        r = group.iloc[-1]
        seeds = _seeds(r)
        train, cost = _values(r, seeds, "train_cost"), _values(r, seeds, "validation_cost")
        success = _values(r, seeds, "validation_success")
        pairs = float(r.get("tune_validation_pairs", np.nan))
        mean, low, high = _mean_interval(train)
        ok = np.isfinite(success)
        s_low, s_high = (
            wilson(round(float((success[ok] * pairs).sum())), int(pairs * ok.sum())) if pairs > 0 else (np.nan,) * 2
        )
        validation[(controller, tuner)] = cost[np.isfinite(cost)]
        rows.append(
            {
                "controller": controller,
                "tuner": r.get("tuner_label") or tuner,
                "name": tuner,
                "seeds": len(seeds),
                "evaluations_per_seed": r.get("tune_evaluations", np.nan) / max(1, len(seeds)),
                "train_cost_mean": mean,
                "train_cost_ci95": f"{low:.3g}..{high:.3g}",
                "validation_cost_mean": float(np.nanmean(cost)) if ok.any() else np.nan,
                "validation_success": float(np.nanmean(success)) if ok.any() else np.nan,
                "success_ci95": f"{s_low:.2f}..{s_high:.2f}",
                "run_id": r["run_id"],
            }
        )
    frame = pd.DataFrame(rows)
    frame["p_vs_wdo"], frame["significant"] = np.nan, ""
    for controller, part in frame.groupby("controller", sort=False):
        reference = validation.get((controller, REFERENCE))
        if reference is None or reference.size < 2:
            continue
        raw = {}
        for name in part["name"]:
            theirs = validation[(controller, name)]
            if name != REFERENCE and theirs.size >= 2:
                raw[name] = float(mannwhitneyu(theirs, reference, alternative="two-sided").pvalue)
        for name, p in holm(raw).items():
            at = (frame["controller"] == controller) & (frame["name"] == name)
            frame.loc[at, "p_vs_wdo"] = p
            frame.loc[at, "significant"] = "yes" if p < ALPHA else "no"
    return frame.sort_values(["controller", "validation_cost_mean"]).drop(columns="name").reset_index(drop=True)


def convergence_figure(frame: pd.DataFrame, client, out: Path) -> str:
    """``tuners_convergence.png``: per controller, each tuner's best training cost over the evaluations, the
    median over seeds drawn and the band between the quartiles; returns its name."""
    from matplotlib.figure import Figure

    controllers = list(dict.fromkeys(frame["controller"]))
    fig = Figure(figsize=(8 * len(controllers), 5.5))
    axes = np.atleast_1d(fig.subplots(1, len(controllers)))
    for ax, controller in zip(axes, controllers):
        for k, (_, row) in enumerate(frame[frame["controller"] == controller].iterrows()):
            run = client.get_run(row["run_id"])
            per_seed = [
                [m.value for m in sorted(client.get_metric_history(row["run_id"], key), key=lambda m: m.step)]
                for key in run.data.metrics
                if key.startswith("tune_seed") and key.endswith("_best_cost")
            ]
            length = min((len(h) for h in per_seed), default=0)
            if length == 0:
                continue
            curves = np.array([h[:length] for h in per_seed])
            x = (np.arange(length) + 1) * row["evaluations_per_seed"] / length
            colour = f"C{k % 10}"
            ax.plot(x, np.median(curves, axis=0), color=colour, label=row["tuner"], ls="-" if k < 10 else "--")
            low, high = np.percentile(curves, [25, 75], axis=0)
            ax.fill_between(x, low, high, color=colour, alpha=0.12)
        ax.set_xlabel("evaluations")
        ax.set_ylabel("best training cost (median over seeds; band: quartiles)")
        ax.set_title(controller)
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "tuners_convergence.png", dpi=100)
    return "tuners_convergence.png"
