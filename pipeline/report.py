"""``task=report``: the paper's tables (4-11), the tuners and the suite, from the MLflow runs of sweeps.

Each table comes from one sweep: the newest finished sweep of an experiment
that makes it (an experiment lists its tables in its ``tables`` setting, and
its sweep's parent run carries them), or the sweep ``report.sweep``.  Ad-hoc
jobs and other experiments' runs never enter a table.  Each cell is the mean
over its run's episodes with the spread; the paper's numbers sit beside ours
with ratio columns.  Markdown and CSV go to ``report.out_dir`` (default
outputs/report/) with figures, and into a ``report`` MLflow run.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from fuzzy import theta_from_yaml
from sim import LEVELS, suite_outcomes

from . import phases, progress, tracking
from .errors import ConfigError
from .report_tuners import convergence_figure, tuners_table
from .report_type2 import type2_figure, type2_table

# The paper's published numbers (docs/paper.md): (path cm, time s) per (table, arena, controller).
PAPER = {
    ("table6", "obstacles", "t1sfls"): (78.6, 7.2),
    ("table6", "obstacles", "fwdo"): (74.4, 6.9),
    ("table6", "walls", "t1sfls"): (103.7, 9.1),
    ("table6", "walls", "fwdo"): (98.2, 8.7),
    ("table7", "ref23_empty", "faisal2013"): (181, None),
    ("table7", "ref23_empty", "fwdo"): (165, None),
    ("table7", "ref23_four", "faisal2013"): (183, None),
    ("table7", "ref23_four", "fwdo"): (173, None),
    ("table8", "ref24_many", "cherroun2013"): (91, None),
    ("table8", "ref24_many", "fwdo"): (84, None),
    ("table9", "obstacles", "t1sfls"): (83.9, 7.7),
    ("table9", "obstacles", "fwdo"): (78.2, 7.3),
    ("table9", "walls", "t1sfls"): (111.3, 9.7),
    ("table9", "walls", "fwdo"): (103.4, 9.2),
}
# What each comparison table is: its arenas, the controller compared with Fuzzy-WDO, its backend and
# profile (None: any).  Which sweep it comes from is the experiments' business (their `tables`).
TABLES = {
    "table6": (("obstacles", "walls"), "t1sfls", "kinematic", "ideal"),
    "fig10": (("dynamic",), "t1sfls", "pybullet", None),
    "table7": (("ref23_empty", "ref23_four"), "faisal2013", "kinematic", "ideal"),
    "table8": (("ref24_many",), "cherroun2013", "kinematic", "ideal"),
    "table9": (("obstacles", "walls"), "t1sfls", "pybullet", "khepera_real"),
}
TITLES = {
    "table6": "Table 6 — simulation (kinematic, ideal robot): T1-SFLS against Fuzzy-WDO",
    "fig10": "Fig 10 — two moving obstacles (PyBullet)",
    "table7": "Table 7 — Fuzzy-WDO against reference [23] (our re-implementation)",
    "table8": "Table 8 — Fuzzy-WDO against reference [24] (our re-implementation)",
    "table9": "Table 9 — 'experiment' (PyBullet, khepera_real profile): T1-SFLS against Fuzzy-WDO",
}
COLUMNS = ["run_id", "artifact_uri", "start", "kind", "controller", "env", "sim", "profile", "tuned", "params_from"]


class Runs:
    """The finished sweeps of a store and, on demand, each sweep's finished jobs."""

    def __init__(self, uri: str, experiment: str, sweep: str | None):
        self.uri, self.client = uri, tracking.client(uri)
        exp = self.client.get_experiment_by_name(experiment)
        self.experiment_id = None if exp is None else exp.experiment_id
        self.sweeps = []  # (parent run, its tables), newest first
        if exp is not None:
            found = self.client.search_runs(
                [exp.experiment_id],
                filter_string="tags.kind = 'sweep' and attributes.status = 'FINISHED'",
                order_by=["attributes.start_time DESC"],
                max_results=10000,
            )
            for parent in found:
                if sweep is None or parent.data.tags.get("sweep_id") == sweep:
                    tables = set(filter(None, parent.data.tags.get("tables", "").split(",")))
                    self.sweeps.append((parent, tables))
        self._jobs = {}

    def source(self, table: str):
        """The parent run of the sweep a table comes from, or None."""
        return next((parent for parent, tables in self.sweeps if table in tables), None)

    def of(self, table: str) -> pd.DataFrame:
        """The finished jobs of the sweep ``table`` comes from (empty if none makes it)."""
        parent = self.source(table)
        if parent is None:
            return pd.DataFrame(columns=COLUMNS)
        run_id = parent.info.run_id
        if run_id not in self._jobs:
            rows = []
            for r in self.client.search_runs(
                [self.experiment_id],
                max_results=50000,
                order_by=["attributes.start_time DESC"],
                filter_string=f"tags.mlflow.parentRunId = '{run_id}' and attributes.status = 'FINISHED'",
            ):
                rows.append(
                    {
                        **dict.fromkeys(COLUMNS, ""),
                        "run_id": r.info.run_id,
                        "artifact_uri": r.info.artifact_uri,
                        "start": r.info.start_time,
                        "seed": r.data.params.get("seed"),
                        **r.data.tags,
                        **r.data.metrics,
                    }
                )
            self._jobs[run_id] = pd.DataFrame(rows, columns=None if rows else COLUMNS)
        return self._jobs[run_id]


def _cell(runs: pd.DataFrame, env: str, controller: str, sim: str | None, profile: str | None):
    pick = runs[(runs["kind"] == "episodes") & (runs["env"] == env) & (runs["controller"] == controller)]
    if sim is not None:
        pick = pick[pick["sim"] == sim]
    if profile is not None:
        pick = pick[pick["profile"] == profile]
    return None if pick.empty else pick.sort_values("start").iloc[-1]


def comparison_table(runs: pd.DataFrame, table: str) -> pd.DataFrame:
    """Per arena: the compared controller, Fuzzy-WDO tuned here on held-out training arenas and, where the sweep
    drove them, Fuzzy-WDO tuned on the arena itself (``fwdo_arena``, the paper's protocol) and the published
    Tables 4-5 parameters (``fwdo_paper``); both beside the paper's own Fuzzy-WDO numbers.  ``held_out_success``:
    the job's controller on held-out benchmark arenas (``episodes.held_out``), what its tuning does elsewhere."""
    envs, other, sim, profile = TABLES[table]
    rows = []
    for env in envs:
        env_rows = []
        for ctrl in (other, "fwdo", "fwdo_arena", "fwdo_paper"):
            cell = _cell(runs, env, ctrl, sim, profile)
            if ctrl in ("fwdo_arena", "fwdo_paper") and cell is None:
                continue
            paper = PAPER.get((table, env, "fwdo" if ctrl.startswith("fwdo") else ctrl), (None, None))
            row = {
                "arena": env,
                "controller": ctrl,
                "episodes": None,
                "reached": None,
                "path_cm": None,
                "path_std": None,
                "time_s": None,
                "time_std": None,
                "paper_path_cm": paper[0],
                "paper_time_s": paper[1],
                "held_out_success": None,
                "run_id": None,
            }
            if cell is not None:
                row.update(
                    episodes=cell.get("episodes"),
                    reached=cell.get("reached"),
                    path_cm=cell.get("path_length_cm"),
                    path_std=cell.get("path_length_cm_std"),
                    time_s=cell.get("time_s"),
                    time_std=cell.get("time_s_std"),
                    held_out_success=cell.get("held_out_reached_rate"),
                    run_id=cell["run_id"],
                )
            env_rows.append(row)
        base = env_rows[0]
        for row in env_rows:
            row["path_ratio_to_" + other] = (
                (row["path_cm"] / base["path_cm"]) if row["path_cm"] and base["path_cm"] else None
            )
            row["paper_path_ratio"] = (
                (row["paper_path_cm"] / base["paper_path_cm"])
                if row["paper_path_cm"] and base["paper_path_cm"]
                else None
            )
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


def wdo_tuning(runs: Runs, tmp: Path):
    """The WDO tuning behind the tables4_5 sweep: (run id, theta (30,)) or None.

    Its jobs tuned (``tuned=here``) or reused one (``params_from``); tunings by other tuners are left out.
    """
    jobs = runs.of("tables4_5")
    jobs = jobs[jobs["tuned"].isin(["here", "reused"])].sort_values("start", ascending=False)
    for _, job in jobs.iterrows():
        run_id = job["run_id"] if job["tuned"] == "here" else job["params_from"]
        if runs.client.get_run(run_id).data.tags.get("tuner") == "wdo":
            return run_id, theta_from_yaml(tracking.download(runs.uri, run_id, "tuned_theta.yaml", tmp / run_id))
    return None


def parameters_table(theta: np.ndarray) -> pd.DataFrame:
    from fuzzy import PAPER_INITIAL, PAPER_TUNED
    from fuzzy.params import theta_to_table

    table = theta_to_table(theta).rename(columns={"a": "a_tuned", "b": "b_tuned", "c": "c_tuned"})
    published = theta_to_table(PAPER_TUNED)
    initial = theta_to_table(PAPER_INITIAL)
    for k in "abc":
        table[f"{k}_published"] = published[k].to_numpy()
        table[f"{k}_untuned"] = initial[k].to_numpy()
    order = [
        "a_tuned",
        "a_published",
        "a_untuned",
        "b_tuned",
        "b_published",
        "b_untuned",
        "c_tuned",
        "c_published",
        "c_untuned",
    ]
    return table[order].reset_index()


def suite_table(suite: pd.DataFrame, uri: str, tmp: Path) -> pd.DataFrame | None:
    suite = suite[suite["kind"] == "suite"]
    if suite.empty:
        return None
    frames = {}
    for _, r in suite.iterrows():
        frames[r["run_id"]] = pd.read_csv(
            tracking.download(uri, r["run_id"], "suite.csv", tmp / r["run_id"], root=r["artifact_uri"])
        )
    rows = []
    for (sensors, level, ctrl), group in suite.groupby(["sensors", "suite_level", "controller"]):
        group = group.sort_values("start").drop_duplicates("seed", keep="last")
        base = suite[
            (suite["sensors"] == sensors) & (suite["suite_level"] == level) & (suite["controller"] == "t1sfls")
        ]
        base_table = frames[base.sort_values("start").iloc[-1]["run_id"]] if not base.empty else None
        ratios = []
        for _, r in group.iterrows():
            mine = frames[r["run_id"]]
            if base_table is not None:
                both = (mine["reached"] == 1) & (base_table["reached"] == 1)
                ratios.append(
                    float((mine["path_length_cm"][both] / base_table["path_length_cm"][both]).median())
                    if both.any()
                    else math.nan
                )
        n = int(group["arenas"].iloc[0])
        rows.append(
            {
                "sensors": sensors,
                "level": level,
                "controller": ctrl,
                "seeds": len(group),
                "arenas": n,
                "success": group["reached_rate"].mean(),
                "success_min": group["reached_rate"].min(),
                "success_max": group["reached_rate"].max(),
                "success_ci95": f"{group['reached_rate_lo'].mean():.2f}-{group['reached_rate_hi'].mean():.2f}",
                "collision": group["collided_rate"].mean(),
                "collision_ci95": f"{group['collided_rate_lo'].mean():.2f}-{group['collided_rate_hi'].mean():.2f}",
                "timeout": group["timeout_rate"].mean(),
                "median_path_ratio_to_t1sfls": float(np.nanmean(ratios)) if ratios else math.nan,
                "median_path_over_optimal": group["median_path_ratio"].mean(),
                "spl": group["spl"].mean(),
            }
        )
    return pd.DataFrame(rows)


LEVEL_ORDER = tuple(LEVELS)


def leaderboard(benchmark: pd.DataFrame, uri: str, tmp: Path) -> tuple[pd.DataFrame, dict] | None:
    """Per level and controller, from the benchmark sweep's suite runs: success with its 95 % Wilson interval,
    collision, the outcome classes, SPL, median path / optimal and time on successes, median smoothness
    (total turning, rad) and the PyBullet check; best first.  Also each run's first-arena trajectory."""

    runs = benchmark[benchmark["kind"] == "suite"]
    if runs.empty:
        return None
    rows, trajectories = [], {}
    for _, r in runs.sort_values("start").drop_duplicates(["suite_level", "controller"], keep="last").iterrows():
        table = pd.read_csv(tracking.download(uri, r["run_id"], "suite.csv", tmp / r["run_id"], root=r["artifact_uri"]))
        path = tracking.download(uri, r["run_id"], "trajectory_0.csv", tmp / r["run_id"], root=r["artifact_uri"])
        trajectories[(r["suite_level"], r["controller_label"])] = pd.read_csv(path)
        o = suite_outcomes(table)
        physics = r.get("physics_arenas", math.nan)
        physics = 0 if pd.isna(physics) else int(physics)
        rows.append(
            {
                "level": r["suite_level"],
                "controller": r["controller_label"],
                "arenas": len(table),
                "success": o["reached_rate"],
                "success_ci95": f"{o['reached_rate_lo']:.2f}-{o['reached_rate_hi']:.2f}",
                "collision": o["collided_rate"],
                **{name: o[f"{name}_rate"] for name in ("trapped", "too_slow", "gave_up")},
                "spl": o["spl"],
                "path_over_optimal": o["median_path_ratio"],
                "time_s": o["median_time_s"],
                "smoothness_rad": o["median_smoothness_rad"],
                "physics_success": r.get("physics_reached_rate", math.nan),
                "physics_collision": r.get("physics_collided_rate", math.nan),
                # the kinematic success on the same (first) arenas the physics check drove
                "kinematic_on_physics_arenas": table["reached"][:physics].mean() if physics else math.nan,
            }
        )
    frame = pd.DataFrame(rows)
    frame["order"] = frame["level"].map({level: i for i, level in enumerate(LEVEL_ORDER)})
    frame = frame.sort_values(["order", "success", "spl"], ascending=[True, False, False]).drop(columns="order")
    return frame.reset_index(drop=True), trajectories


def ablation_table(frame: pd.DataFrame) -> pd.DataFrame | None:
    """The fusion navigator's rows of the leaderboard side by side: success and SPL per level for the tuned
    navigator, each variant with a part taken away, and the hand-set one (no tuning)."""
    fusion = frame[frame["controller"].str.startswith("Fusion")]
    if fusion["controller"].nunique() < 2:
        return None
    wide = fusion.pivot_table(index="controller", columns="level", values=["success", "spl"], sort=False)
    levels = [level for level in LEVEL_ORDER if level in wide["success"].columns]
    table = pd.concat({level: wide.xs(level, axis=1, level=1)[["success", "spl"]] for level in levels}, axis=1)
    table.columns = [f"{level} {what}" for level, what in table.columns]
    return table.sort_values(f"{levels[0]} success", ascending=False).reset_index()


def _leaderboard_figures(frame: pd.DataFrame, trajectories: dict, out: Path) -> list[str]:
    """A success-vs-SPL scatter per level, and one arena per level with every controller's trajectory."""
    from matplotlib import colormaps
    from matplotlib.figure import Figure

    from sim import benchmark_arenas, plot_episodes

    levels = [level for level in LEVEL_ORDER if level in set(frame["level"])]
    controllers = list(dict.fromkeys(frame["controller"]))
    palette = colormaps["tab20"]
    colour = {name: palette(i % 20) for i, name in enumerate(controllers)}
    fig = Figure(figsize=(4 * len(levels), 4.4))
    for ax, level in zip(fig.subplots(1, len(levels), squeeze=False)[0], levels):
        for _, r in frame[frame["level"] == level].iterrows():
            ax.scatter(r["success"], r["spl"], color=colour[r["controller"]], s=40, label=r["controller"])
            at = (r["success"], r["spl"])
            ax.annotate(r["controller"], at, fontsize=7, xytext=(3, 3), textcoords="offset points")
        ax.set_xlim(-0.02, 1.02)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("success")
        ax.set_ylabel("SPL")
        ax.set_title(level)
        ax.plot([0, 1], [0, 1], ":", color="0.6", lw=1)  # SPL cannot exceed success
    fig.tight_layout()
    fig.savefig(out / "leaderboard_success_spl.png", dpi=100)
    columns = min(3, len(levels) + 1)
    rows = -(-(len(levels) + 1) // columns)
    fig = Figure(figsize=(5.5 * columns, 5.5 * rows))
    axes = fig.subplots(rows, columns, squeeze=False).ravel()
    for ax, level in zip(axes, levels):
        names = [name for name in controllers if (level, name) in trajectories]
        plot_episodes(
            benchmark_arenas(level, 1)[0],
            [trajectories[(level, name)] for name in names],
            names,
            colours=[colour[name] for name in names],
            ax=ax,
        )
        ax.set_title(f"{level}: the benchmark's first arena")
        handles, labels = ax.get_legend_handles_labels()
        ax.get_legend().remove()
    for ax in axes[len(levels) :]:
        ax.axis("off")
    labels = ["optimal path" if label.startswith("optimal") else label for label in labels]
    axes[len(levels)].legend(handles, labels, loc="center", fontsize=10)  # one legend for every panel
    fig.tight_layout()
    fig.savefig(out / "leaderboard_arenas.png", dpi=90)
    return ["leaderboard_success_spl.png", "leaderboard_arenas.png"]


def _leaderboard_animations(frame: pd.DataFrame, trajectories: dict, out: Path) -> list[str]:
    """Per level, a GIF of the leader (the first row: most successes, then SPL) in the benchmark's first arena."""
    from sim import benchmark_arenas
    from sim.animation import animate_episode

    written = []
    for level in dict.fromkeys(frame["level"]):
        leader = frame[frame["level"] == level].iloc[0]["controller"]
        name = f"leaderboard_{level}.gif"
        animate_episode(
            benchmark_arenas(level, 1)[0], trajectories[(level, leader)], out / name, title=f"{leader}, {level}"
        )
        written.append(name)
    return written


def _markdown(title: str, table: pd.DataFrame, note: str = "") -> str:
    shown = table.drop(columns=[c for c in table.columns if c == "run_id"])
    text = shown.to_markdown(index=False, floatfmt=".3g")
    return f"## {title}\n\n{note}\n\n{text}\n" if note else f"## {title}\n\n{text}\n"


PAPER_PANELS = ("table6", "fig10", "table7", "table8")  # the tables whose arenas the trajectory figure draws


def trajectory_panels(runs: Runs) -> list[tuple[str, str, str | None, list]]:
    """(arena, sim, profile, its cells) for each paper arena its table's sweep drove, a cell (the newest job) per
    controller driven in it, T1-SFLS and Fuzzy-WDO first."""
    panels = []
    for table in PAPER_PANELS:
        envs, _, sim, profile = TABLES[table]
        jobs = runs.of(table)
        for env in envs:
            names = set(jobs.loc[(jobs["kind"] == "episodes") & (jobs["env"] == env), "controller"])
            names = sorted(names, key=lambda name: (name not in ("t1sfls", "fwdo"), name != "t1sfls", name))
            cells = [cell for name in names if (cell := _cell(jobs, env, name, sim, profile)) is not None]
            if cells:
                panels.append((env, sim, profile, cells))
    return panels


def _tag(cell: pd.Series, key: str, default: str) -> str:
    """A job's tag, or ``default`` for a job logged before the tag existed."""
    value = cell.get(key)
    return value if isinstance(value, str) and value else default


def trajectory_figure(runs: Runs, tmp: Path):
    """The first episode of every controller driven on each paper arena, a panel per arena driven (none empty);
    None when no paper arena was driven."""
    from matplotlib.figure import Figure

    from sim import plot_episodes
    from sim.episode import Episode

    from .arenas import named_arena

    panels = trajectory_panels(runs)
    if not panels:
        return None
    columns = min(3, math.ceil(math.sqrt(len(panels))))
    rows = math.ceil(len(panels) / columns)
    fig = Figure(figsize=(5 * columns, 5 * rows))
    axes = fig.subplots(rows, columns, squeeze=False).ravel()
    for ax, (env, sim, profile, cells) in zip(axes, panels):
        episodes = []
        for cell in cells:
            path = tracking.download(runs.uri, cell["run_id"], "trajectories/trajectory_0.csv", tmp / cell["run_id"])
            episodes.append(Episode(pd.read_csv(path), {}))
        labels = [_tag(cell, "controller_label", cell["controller"]) for cell in cells]
        colours = [_tag(cell, "controller_colour", "0.3") for cell in cells]
        plot_episodes(named_arena(env), episodes, labels, colours=colours, ax=ax)
        ax.set_title(f"{env} ({sim}{'' if profile is None else ', ' + profile})")
    for ax in axes[len(panels) :]:
        fig.delaxes(ax)
    fig.tight_layout()
    return fig


def _tuning_figures(runs: Runs, run_id: str, theta: np.ndarray, out: Path) -> list[str]:
    from matplotlib.figure import Figure

    from fuzzy import PAPER_INITIAL
    from fuzzy.plots import plot_membership

    plot_membership(PAPER_INITIAL, theta).savefig(out / "membership_before_after.png", dpi=100)
    history = runs.client.get_metric_history(run_id, "tune_best_cost")
    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    ax.plot([m.step for m in history], [m.value for m in history], "o-")
    ax.set_xlabel("iteration")
    ax.set_ylabel("best training cost")
    ax.set_title(f"WDO convergence (tuning run {run_id[:8]})")
    fig.savefig(out / "wdo_convergence.png", dpi=100)
    return ["membership_before_after.png", "wdo_convergence.png"]


@dataclass
class _Sections:
    """The report being written: its markdown parts, its figures and how many tables it has."""

    runs: Runs
    out: Path
    parts: list
    figures: list = field(default_factory=list)
    written: int = 0

    def add(self, name: str, frame: pd.DataFrame, title: str, note: str = "") -> None:
        """A table: its CSV, and its markdown under ``title`` naming the sweep it comes from."""
        frame.to_csv(self.out / f"{name}.csv", index=False)
        source = self.runs.source(name).data.tags
        where = f"Sweep `{source.get('sweep_id')}` (experiment={source.get('experiment') or '?'})."
        self.parts.append(_markdown(title, frame, f"{where} {note}".strip()))
        self.written += 1


INTRO = (
    "# Report\n",
    "Runs from `{uri}`. Each table comes from one sweep (named under it): the newest "
    "finished sweep of an experiment that makes it. Each cell is the mean over its run's episodes (jittered "
    "starts, sensor noise) ± the standard deviation. The paper's numbers are single runs on its own layouts "
    "(ours are published as YAML in conf/env); compare ratios, not absolutes.\n",
)
LEADERBOARD_NOTE = (
    "## Leaderboard — the held-out benchmark\n\nSweep `{sweep}` "
    "(experiment=benchmark), kinematic; `physics_*` on the first 20 arenas under PyBullet "
    "(khepera_real), `kinematic_on_physics_arenas` the kinematic success on those. success_ci95: 95 % "
    "Wilson interval. trapped: timed out while revisiting the "
    "same places; too_slow: timed out while progressing. path_over_optimal, time_s and smoothness_rad "
    "(total turning): medians on successes.\n"
)


def build_report(conf) -> dict:
    """Write the report; returns {"tables": number written}."""
    phases.enter("report")
    uri = tracking.tracking_uri(conf.tracking.uri)
    out = Path(conf.report.out_dir)
    if not out.is_absolute():
        out = tracking.PROJECT_ROOT / out
    runs = Runs(uri, conf.tracking.experiment, conf.report.sweep)
    if not runs.sweeps:  # nothing to report: a user error, and no empty folder left behind
        which = f"sweep {conf.report.sweep!r}" if conf.report.sweep else "finished sweeps"
        raise ConfigError(
            f"task=report: no {which} in {uri} (experiment {conf.tracking.experiment!r}): run an experiment "
            "first, e.g. python -m pipeline experiment=paper"
        )
    out.mkdir(parents=True, exist_ok=True)
    report = _Sections(runs, out, [INTRO[0], INTRO[1].format(uri=uri)])
    with tempfile.TemporaryDirectory() as tmp_name, progress.bar(4, "report", unit=" parts") as parts_done:
        tmp = Path(tmp_name)
        _paper_sections(report, tmp)
        parts_done.update(1)
        _benchmark_sections(report, uri, tmp)
        parts_done.update(1)
        if (fig := trajectory_figure(runs, tmp)) is not None:
            fig.savefig(out / "trajectories.png", dpi=100)
            report.figures.insert(0, "trajectories.png")
        parts_done.update(1)
        parts = report.parts + [f"![{f}]({f})\n" for f in report.figures]
        (out / "report.md").write_text("\n".join(parts))
        with tracking.JobRun(
            uri, conf.tracking.experiment, run_name="report", tags={"kind": "report"}, folder=out
        ) as run:
            for path in sorted(out.iterdir()):
                if path.name not in (tracking.JOURNAL, tracking.SYNCED):
                    run.log_artifact(path, "report")
            run.log_metrics({"tables": report.written})
    print(f"report: {report.written} table{'' if report.written == 1 else 's'} in {out / 'report.md'}")
    return {"tables": report.written}


def _paper_sections(report: _Sections, tmp: Path) -> None:
    """The paper's tables (4-11) and the tuners' table, each from the newest sweep that makes it."""
    runs = report.runs
    tuned = wdo_tuning(runs, tmp)
    if tuned is not None:
        report.add(
            "tables4_5",
            parameters_table(tuned[1]),
            "Tables 4-5 — parameters tuned here by WDO beside the published and untuned ones",
            f"Tuning run `{tuned[0]}`. In weighted-average mode the outputs' a and "
            "b do not change the output. Published m_r/m_l Low c lie outside their own bounds.",
        )
        report.figures.extend(_tuning_figures(runs, *tuned, report.out))
    for table in TABLES:
        frame = comparison_table(runs.of(table), table)
        if frame["path_cm"].notna().any():
            report.add(table, frame, TITLES[table])
    gaps = gap_table(runs.of("tables10_11"))
    if gaps[["sim_path", "real_path"]].notna().all(axis=1).any():
        report.add(
            "tables10_11",
            gaps,
            "Tables 10-11 — simulation (kinematic ideal) against 'experiment' (PyBullet khepera_real)",
            "Paper: 4.86-6.82 % in path length, 5.43-6.49 % in time.",
        )
    frame = tuners_table(runs.of("tuners"))
    if frame is not None:
        note = (
            "Per controller and tuner over its seeds: the final training cost's mean and 95 % t interval, and "
            "the validation pool's cost and success (95 % Wilson interval over every seed's pairs). p_vs_wdo: "
            "Mann-Whitney U of the seeds' validation costs against WDO's, Holm-corrected; significant at 0.05."
        )
        report.add("tuners", frame, "Tuners at equal budgets", note)
        report.figures.append(convergence_figure(frame, runs.client, report.out))


def _benchmark_sections(report: _Sections, uri: str, tmp: Path) -> None:
    """The held-out suite's table, the type-2 comparison, and the benchmark's leaderboard per level with its
    ablation and figures."""
    runs, out = report.runs, report.out
    type2 = type2_table(runs.of("type2"), uri, tmp)
    if type2 is not None:
        note = (
            "Success on the same held-out arenas (95 % Wilson intervals); p_mcnemar: exact McNemar test of the "
            "arenas one reaches and the other does not, p_holm that Holm-corrected over the table's comparisons "
            "(significant at 0.05). Tuned pairs: both tuned by WDO at equal budget."
        )
        report.add("type2", type2, "Type-2 against type-1 under sensor noise", note)
        report.figures.append(type2_figure(type2, out))
    frame = suite_table(runs.of("suite"), uri, tmp)
    if frame is not None:
        report.add("suite", frame, "Suite — generated arenas held out")
    board = leaderboard(runs.of("benchmark"), uri, tmp)
    if board is None:
        return
    frame, trajectories = board
    frame.to_csv(out / "leaderboard.csv", index=False)
    report.parts.append(LEADERBOARD_NOTE.format(sweep=runs.source("benchmark").data.tags.get("sweep_id")))
    for level in dict.fromkeys(frame["level"]):
        shown = frame[frame["level"] == level].drop(columns="level")
        report.parts.append(_markdown(f"Leaderboard — {level}", shown))
    ablation = ablation_table(frame)
    if ablation is not None:
        ablation.to_csv(out / "ablation.csv", index=False)
        note = "Each variant drives the shipped tuned values with one part off; Fusion (hand-set) is the untuned one."
        report.parts.append(_markdown("Ablation — the fusion navigator without each part", ablation, note))
    report.figures.extend(_leaderboard_figures(frame, trajectories, out))
    report.figures.extend(_leaderboard_animations(frame, trajectories, out))
    report.written += 1
