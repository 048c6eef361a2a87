"""``task=report``: the paper's tables (4-11), the tuners and the suite, from the MLflow runs.

Each cell is the newest finished run of its (arena, controller, backend,
profile): the mean over its episodes with the spread.  The paper's numbers sit
beside ours with ratio columns.  Markdown and CSV go to ``report.out_dir``
(default outputs/report/) with figures, and into a ``report`` MLflow run.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from . import tracking

# The paper's published numbers (DESIGN section 2): (path cm, time s) per (table, arena, controller).
PAPER = {
    ("table6", "obstacles", "t1sfls"): (78.6, 7.2), ("table6", "obstacles", "fwdo"): (74.4, 6.9),
    ("table6", "walls", "t1sfls"): (103.7, 9.1), ("table6", "walls", "fwdo"): (98.2, 8.7),
    ("table7", "ref23_empty", "faisal2013"): (181, None), ("table7", "ref23_empty", "fwdo"): (165, None),
    ("table7", "ref23_four", "faisal2013"): (183, None), ("table7", "ref23_four", "fwdo"): (173, None),
    ("table8", "ref24_many", "cherroun2013"): (91, None), ("table8", "ref24_many", "fwdo"): (84, None),
    ("table9", "obstacles", "t1sfls"): (83.9, 7.7), ("table9", "obstacles", "fwdo"): (78.2, 7.3),
    ("table9", "walls", "t1sfls"): (111.3, 9.7), ("table9", "walls", "fwdo"): (103.4, 9.2),
}
# Which runs make each table: arenas, the controller compared with Fuzzy-WDO, backend, profile.
TABLES = {
    "table6": (("obstacles", "walls"), "t1sfls", "kinematic", "ideal"),
    "fig10": (("dynamic",), "t1sfls", None, None),
    "table7": (("ref23_empty", "ref23_four"), "faisal2013", "kinematic", "ideal"),
    "table8": (("ref24_many",), "cherroun2013", "kinematic", "ideal"),
    "table9": (("obstacles", "walls"), "t1sfls", "pybullet", "khepera_real"),
}
TITLES = {
    "table6": "Table 6 — simulation (kinematic, ideal robot): T1-SFLS against Fuzzy-WDO",
    "fig10": "Fig 10 — two moving obstacles",
    "table7": "Table 7 — Fuzzy-WDO against reference [23] (our re-implementation)",
    "table8": "Table 8 — Fuzzy-WDO against reference [24] (our re-implementation)",
    "table9": "Table 9 — 'experiment' (PyBullet, khepera_real profile): T1-SFLS against Fuzzy-WDO",
}


def _runs(uri: str, experiment: str, sweep: str | None) -> pd.DataFrame:
    c = tracking.client(uri)
    exp = c.get_experiment_by_name(experiment)
    if exp is None:
        return pd.DataFrame()
    rows = []
    for r in c.search_runs([exp.experiment_id], filter_string="attributes.status = 'FINISHED'",
                           order_by=["attributes.start_time DESC"], max_results=50000):
        tags = r.data.tags
        if tags.get("kind") not in ("episodes", "tuning", "suite") or (sweep and tags.get("sweep_id") != sweep):
            continue
        rows.append({"run_id": r.info.run_id, "start": r.info.start_time, **{k: tags.get(k, "") for k in (
            "kind", "controller", "controller_label", "env", "sim", "profile", "sensors", "table", "suite_level",
            "tuner", "tune_key", "tuned")}, "seed": r.data.params.get("seed"), **r.data.metrics})
    return pd.DataFrame(rows)


def _cell(runs: pd.DataFrame, env: str, controller: str, sim: str | None, profile: str | None):
    pick = runs[(runs["kind"] == "episodes") & (runs["env"] == env) & (runs["controller"] == controller)]
    if sim is not None:
        pick = pick[(pick["sim"] == sim) & (pick["profile"] == profile)]
    return None if pick.empty else pick.sort_values("start").iloc[-1]


def _fmt(mean, std=None, digits=1):
    if mean is None or (isinstance(mean, float) and math.isnan(mean)):
        return "—"
    return f"{mean:.{digits}f}" + (f" ± {std:.{digits}f}" if std is not None and not math.isnan(std) else "")


def comparison_table(runs: pd.DataFrame, table: str) -> pd.DataFrame:
    """Per arena: the compared controller, Fuzzy-WDO tuned here and, where a sweep drove them (experiment=paper),
    the published Tables 4-5 parameters (``fwdo_paper``, beside the paper's own Fuzzy-WDO numbers)."""
    envs, other, sim, profile = TABLES[table]
    rows = []
    for env in envs:
        env_rows = []
        for ctrl in (other, "fwdo", "fwdo_paper"):
            cell = _cell(runs, env, ctrl, sim, profile)
            if ctrl == "fwdo_paper" and cell is None:
                continue
            paper = PAPER.get((table, env, "fwdo" if ctrl == "fwdo_paper" else ctrl), (None, None))
            row = {"arena": env, "controller": ctrl, "episodes": None, "reached": None, "path_cm": None,
                   "path_std": None, "time_s": None, "time_std": None, "paper_path_cm": paper[0],
                   "paper_time_s": paper[1], "run_id": None}
            if cell is not None:
                row.update(episodes=cell.get("episodes"), reached=cell.get("reached"),
                           path_cm=cell.get("path_length_cm"), path_std=cell.get("path_length_cm_std"),
                           time_s=cell.get("time_s"), time_std=cell.get("time_s_std"), run_id=cell["run_id"])
            env_rows.append(row)
        base = env_rows[0]
        for row in env_rows:
            row["path_ratio_to_" + other] = (row["path_cm"] / base["path_cm"]) if row["path_cm"] and base["path_cm"] \
                else None
            row["paper_path_ratio"] = (row["paper_path_cm"] / base["paper_path_cm"]) \
                if row["paper_path_cm"] and base["paper_path_cm"] else None
        rows.extend(env_rows)
    return pd.DataFrame(rows)


def gap_table(runs: pd.DataFrame) -> pd.DataFrame:
    """Tables 10-11: kinematic ideal ('simulation') against PyBullet khepera_real ('experiment')."""
    rows = []
    for env in ("obstacles", "walls"):
        for ctrl in ("t1sfls", "fwdo"):
            sim = _cell(runs, env, ctrl, "kinematic", "ideal")
            real = _cell(runs, env, ctrl, "pybullet", "khepera_real")
            row = {"arena": env, "controller": ctrl}
            for metric, label in (("path_length_cm", "path"), ("time_s", "time")):
                s = None if sim is None else sim.get(metric)
                r = None if real is None else real.get(metric)
                row[f"sim_{label}"], row[f"real_{label}"] = s, r
                row[f"{label}_gap_pct"] = 100 * abs(r - s) / s if s and r else None
            rows.append(row)
    return pd.DataFrame(rows)


def parameters_table(runs: pd.DataFrame, uri: str, tmp: Path):
    from fuzzy import PAPER_INITIAL, PAPER_TUNED
    from fuzzy.params import theta_to_table

    tuned = runs[(runs["tuned"] == "here")].sort_values("start") if "tuned" in runs else runs.iloc[0:0]
    if tuned.empty:
        return None, None
    run_id = tuned.iloc[-1]["run_id"]
    import yaml

    theta = np.array(yaml.safe_load(tracking.download(uri, run_id, "tuned_theta.yaml", tmp).read_text())["theta"])
    table = theta_to_table(theta).rename(columns={"a": "a_tuned", "b": "b_tuned", "c": "c_tuned"})
    published = theta_to_table(PAPER_TUNED)
    initial = theta_to_table(PAPER_INITIAL)
    for k in "abc":
        table[f"{k}_published"] = published[k].to_numpy()
        table[f"{k}_untuned"] = initial[k].to_numpy()
    order = ["a_tuned", "a_published", "a_untuned", "b_tuned", "b_published", "b_untuned", "c_tuned", "c_published",
             "c_untuned"]
    return table[order].reset_index(), (run_id, theta)


def suite_table(runs: pd.DataFrame, uri: str, tmp: Path) -> pd.DataFrame | None:
    suite = runs[runs["kind"] == "suite"] if "kind" in runs else runs.iloc[0:0]
    if suite.empty:
        return None
    frames = {}
    for _, r in suite.iterrows():
        frames[r["run_id"]] = pd.read_csv(tracking.download(uri, r["run_id"], "suite.csv", tmp / r["run_id"]))
    rows = []
    for (sensors, level, ctrl), group in suite.groupby(["sensors", "suite_level", "controller"]):
        group = group.sort_values("start").drop_duplicates("seed", keep="last")
        base = suite[(suite["sensors"] == sensors) & (suite["suite_level"] == level) & (suite["controller"] == "t1sfls")]
        base_table = frames[base.sort_values("start").iloc[-1]["run_id"]] if not base.empty else None
        ratios = []
        for _, r in group.iterrows():
            mine = frames[r["run_id"]]
            if base_table is not None:
                both = (mine["reached"] == 1) & (base_table["reached"] == 1)
                ratios.append(float((mine["path_length_cm"][both] / base_table["path_length_cm"][both]).median())
                              if both.any() else math.nan)
        n = int(group["arenas"].iloc[0])
        rows.append({
            "sensors": sensors, "level": level, "controller": ctrl, "seeds": len(group), "arenas": n,
            "success": group["reached_rate"].mean(), "success_min": group["reached_rate"].min(),
            "success_max": group["reached_rate"].max(),
            "success_ci95": f"{group['reached_rate_lo'].mean():.2f}-{group['reached_rate_hi'].mean():.2f}",
            "collision": group["collided_rate"].mean(),
            "collision_ci95": f"{group['collided_rate_lo'].mean():.2f}-{group['collided_rate_hi'].mean():.2f}",
            "timeout": group["timeout_rate"].mean(),
            "median_path_ratio_to_t1sfls": float(np.nanmean(ratios)) if ratios else math.nan,
            "median_path_over_optimal": group["median_path_ratio"].mean(), "spl": group["spl"].mean()})
    return pd.DataFrame(rows)


def tuners_table(runs: pd.DataFrame) -> pd.DataFrame | None:
    tuning = runs[(runs["kind"] == "tuning") & (runs["table"] == "tuners")] if "kind" in runs else runs.iloc[0:0]
    if tuning.empty:
        return None
    rows = []
    for tuner, group in tuning.sort_values("start").groupby("tuner"):
        r = group.iloc[-1]
        seeds = sorted({int(k.split("_")[1][4:]) for k in r.index if k.startswith("tune_seed") and
                        k.endswith("_train_cost") and not pd.isna(r[k])})
        get = lambda name: [r.get(f"tune_seed{s}_{name}") for s in seeds]  # noqa: E731
        rows.append({"tuner": tuner, "evaluations": r.get("tune_evaluations"),
                     "train_cost_best": np.nanmin(get("train_cost")), "train_cost_mean": np.nanmean(get("train_cost")),
                     "validation_cost_mean": np.nanmean(get("validation_cost")) if any(
                         v is not None for v in get("validation_cost")) else None,
                     "validation_success_mean": np.nanmean(get("validation_success")) if any(
                         v is not None for v in get("validation_success")) else None, "seeds": len(seeds)})
    return pd.DataFrame(rows)


def _markdown(title: str, table: pd.DataFrame, note: str = "") -> str:
    shown = table.drop(columns=[c for c in table.columns if c == "run_id"])
    text = shown.to_markdown(index=False, floatfmt=".3g") if _has_tabulate() else shown.to_string(index=False)
    return f"## {title}\n\n{note}\n\n{text}\n" if note else f"## {title}\n\n{text}\n"


def _has_tabulate() -> bool:
    try:
        import tabulate  # noqa: F401

        return True
    except ImportError:
        return False


def _trajectory_figure(runs, uri, tmp: Path, out: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sim import plot_episodes
    from sim.episode import Episode

    from .arenas import named_arena

    envs = ["obstacles", "walls", "dynamic", "ref23_empty", "ref23_four", "ref24_many"]
    fig, axes = plt.subplots(2, 3, figsize=(15, 10))
    for ax, env in zip(axes.ravel(), envs):
        eps, labels, colours = [], [], []
        for ctrl, label, colour in (("t1sfls", "T1-SFLS", "green"), ("fwdo", "Fuzzy-WDO", "red"),
                                    ("faisal2013", "[23] re-impl.", "tab:blue"),
                                    ("cherroun2013", "[24] re-impl.", "tab:purple")):
            cell = _cell(runs, env, ctrl, None, None)
            if cell is None:
                continue
            path = tracking.download(uri, cell["run_id"], "trajectories/trajectory_0.csv", tmp / cell["run_id"])
            eps.append(Episode(pd.read_csv(path), {}))
            labels.append(label)
            colours.append(colour)
        plot_episodes(named_arena(env), eps, labels, colours=colours, ax=ax)
        ax.set_title(env)
    fig.tight_layout()
    fig.savefig(out / "trajectories.png", dpi=100)
    plt.close(fig)


def build_report(cfg: dict) -> dict:
    """Write the report; returns {"tables": number written}."""
    uri = tracking.tracking_uri(cfg["tracking"]["uri"])
    out = Path(cfg["report"]["out_dir"])
    if not out.is_absolute():
        out = tracking.PROJECT_ROOT / out
    out.mkdir(parents=True, exist_ok=True)
    runs = _runs(uri, cfg["tracking"]["experiment"], cfg["report"]["sweep"])
    if runs.empty:
        print(f"no finished runs in {uri} (experiment {cfg['tracking']['experiment']!r}): run an experiment first")
        return {"tables": 0}
    parts = ["# Report\n", f"Runs from `{uri}`; each cell is the newest finished run of its kind, the mean over its "
             "episodes (jittered starts, sensor noise) ± the standard deviation. The paper's numbers are single "
             "runs on its own layouts (ours are published as YAML in conf/env); compare ratios, not absolutes.\n"]
    written = 0
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        params, tuned = parameters_table(runs, uri, tmp)
        if params is not None:
            params.to_csv(out / "tables4_5.csv", index=False)
            parts.append(_markdown("Tables 4-5 — tuned parameters (ours) beside the published and untuned ones",
                                   params, f"Tuning run `{tuned[0]}`. In weighted-average mode the outputs' a and b "
                                   "do not change the output. Published m_r/m_l Low c lie outside their own bounds."))
            written += 1
        for table in TABLES:
            frame = comparison_table(runs, table)
            if frame[["path_cm"]].notna().any().any():
                frame.to_csv(out / f"{table}.csv", index=False)
                parts.append(_markdown(TITLES[table], frame))
                written += 1
        gaps = gap_table(runs)
        if gaps[["sim_path", "real_path"]].notna().all(axis=1).any():
            gaps.to_csv(out / "tables10_11.csv", index=False)
            parts.append(_markdown("Tables 10-11 — simulation (kinematic ideal) against 'experiment' (PyBullet "
                                   "khepera_real)", gaps, "Paper: 4.86-6.82 % in path length, 5.43-6.49 % in time."))
            written += 1
        for name, frame, title in (("tuners", tuners_table(runs), "Tuners at equal budgets"),
                                   ("suite", suite_table(runs, uri, tmp), "Suite — generated arenas held out")):
            if frame is not None:
                frame.to_csv(out / f"{name}.csv", index=False)
                parts.append(_markdown(title, frame))
                written += 1
        figures = []
        if not runs[runs["kind"] == "episodes"].empty:
            _trajectory_figure(runs, uri, tmp, out)
            figures.append("trajectories.png")
        if tuned is not None:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt

            from fuzzy import PAPER_INITIAL
            from fuzzy.plots import plot_membership

            fig = plot_membership(PAPER_INITIAL, tuned[1])
            fig.savefig(out / "membership_before_after.png", dpi=100)
            plt.close(fig)
            history = tracking.client(uri).get_metric_history(tuned[0], "tune_best_cost")
            fig, ax = plt.subplots(figsize=(6, 4))
            ax.plot([m.step for m in history], [m.value for m in history], "o-")
            ax.set_xlabel("iteration")
            ax.set_ylabel("best training cost")
            ax.set_title("WDO convergence")
            fig.savefig(out / "wdo_convergence.png", dpi=100)
            plt.close(fig)
            figures += ["membership_before_after.png", "wdo_convergence.png"]
        parts += [f"![{f}]({f})\n" for f in figures]
    (out / "report.md").write_text("\n".join(parts))
    with tracking.JobRun(uri, cfg["tracking"]["experiment"], run_name="report", tags={"kind": "report"}) as run:
        for path in sorted(out.iterdir()):
            run.log_artifact(path, "report")
        run.log_metrics({"tables": written})
    print(f"report: {written} tables in {out / 'report.md'}")
    return {"tables": written}
