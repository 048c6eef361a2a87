"""One Hydra job: check the config, open its MLflow run, tune or reuse, run the episodes, log everything."""

from __future__ import annotations

import math
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from sim import METRICS, run_episode, sensor_model
from sim.physics import PhysicsSettings

from . import arenas as arena_pool
from . import controllers, tracking, tuning, warmup
from .checks import check_config
from .errors import ConfigError

SUMMARY = ("reached", "collided", "timeout", "path_length_cm", "time_s", "path_ratio", "spl", "min_clearance_cm")


def git_commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=tracking.PROJECT_ROOT, capture_output=True,
                             text=True, timeout=5)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def run_job(cfg: dict, *, sweep_dir: str | None = None, job_num: int | None = None,
            warm: warmup.Helper | None = None, store: tracking.StoreHelper | None = None) -> dict:
    """Run one job of a resolved config (the ``hydra`` node removed); returns the summary metrics.

    ``warm``: a kernel warm-up helper to wait for before the first kernel call;
    ``store``: where the MLflow calls go (default: this process).  Raises
    ConfigError for user errors before any run exists.
    """
    check_config(cfg)
    arena = arena_pool.job_arena(cfg["env"])
    if cfg["task"] == "report":
        from .report import build_report

        return build_report(cfg)
    task = tuning.training_task(cfg["optimiser"]["training"], cfg["seed"]) if _needs_tuning(cfg) else None
    uri = tracking.tracking_uri(cfg["tracking"]["uri"])
    store = store or tracking.LocalStore()
    parent = None
    if sweep_dir is not None and (Path(sweep_dir) / tracking.PARENT_FILE).exists():
        parent = (Path(sweep_dir) / tracking.PARENT_FILE).read_text().strip()
    c = cfg["controller"]
    where = f"{cfg['suite']['level']} suite" if cfg["task"] == "suite" else arena.name
    name = f"{cfg['task']} {c['name']} {where}" + ("" if job_num is None else f" #{job_num}")
    kind = {"tune": "tuning", "suite": "suite"}.get(cfg["task"], "episodes")
    tags = {"kind": kind, "controller": c["name"], "suite_level": cfg["suite"]["level"] if kind == "suite" else "",
            "controller_label": c["label"], "env": arena.name, "sim": cfg["sim"]["backend"],
            "profile": cfg["sim"]["profile"], "sensors": cfg["sensors"], "git_commit": git_commit(),
            "figure": arena.figure or "", "table": cfg.get("table") or "",
            "sweep_id": Path(sweep_dir).name if sweep_dir else ""}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        source = _source(cfg, task, uri, out, store)
        with tracking.JobRun(uri, cfg["tracking"]["experiment"], run_name=name, tags=tags,
                             parent_run_id=parent, store=store) as run:
            run.log_params(tracking.flatten(cfg))
            (out / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
            run.log_artifact(out / "config.yaml")
            if "key" in source:
                if warm is not None:
                    warm.wait(warmup.parts_for(cfg, tuning=True))
                theta = _tune_here(cfg, task, source["key"], run, out)
            else:
                theta = source["theta"]
                run.set_tags(source["tags"])
            if warm is not None:
                warm.wait(warmup.parts_for(cfg))
            if cfg["task"] == "tune":
                summary = {"tuned": 1.0}
                print(f"tuned: run {run.run_id} (key {source.get('key')})")
            elif cfg["task"] == "suite":
                summary = _suite(cfg, theta, run, out)
            else:
                # the membership figure belongs to the run that made the parameters (a reused run links it)
                summary = _episodes(cfg, arena, theta, run, out, membership="key" in source or not source["tags"])
    return summary


def _needs_tuning(cfg: dict) -> bool:
    return cfg["task"] == "tune" or (cfg["controller"]["name"] == "fwdo" and not cfg["controller"]["params_from"])


def _theta_file(theta: np.ndarray, path: Path, **info) -> Path:
    from fuzzy.params import theta_to_dict

    path.write_text(yaml.safe_dump({"theta": [float(v) for v in theta], "parameters": theta_to_dict(theta), **info},
                                   sort_keys=False))
    return path


def _load_theta(path: Path) -> np.ndarray:
    theta = np.array(yaml.safe_load(path.read_text())["theta"], dtype=np.float64)
    if theta.shape != (30,) or not np.isfinite(theta).all():
        raise ConfigError(f"{path.name}: expected 30 finite parameters")
    return theta


def _source(cfg: dict, task, uri: str, out: Path, store) -> dict:
    """Where this job's fuzzy parameters come from, decided before its run exists (user errors first).

    Returns {"theta": ..., "tags": {...}} when they are known, or {"key": ...}
    when they must be tuned in this job.
    """
    c = cfg["controller"]
    if cfg["task"] != "tune" and c["name"] != "fwdo":
        theta = controllers.fixed_theta(c)
        return {"theta": None if theta is None else np.asarray(theta, dtype=np.float64), "tags": {}}
    if cfg["task"] != "tune" and c["params_from"]:
        try:
            path = tracking.download(uri, c["params_from"], "tuned_theta.yaml", out, store)
        except Exception as error:  # noqa: BLE001 - MLflow raises several kinds here
            first = str(error).splitlines()[0] if str(error) else type(error).__name__
            raise ConfigError(f"controller.params_from={c['params_from']}: no tuned parameters there ({first})") \
                from None
        return {"theta": _load_theta(path), "tags": {"params_from": c["params_from"], "tuned": "given"}}
    key = tuning.tune_key(cfg["optimiser"], c, cfg["sensors"], cfg["seed"], task)
    if cfg["task"] != "tune":
        found = tracking.newest_finished_run(uri, cfg["tracking"]["experiment"], f"tags.tune_key = '{key}'", store)
        if found is not None:
            theta = _load_theta(tracking.download(uri, found, "tuned_theta.yaml", out, store))
            return {"theta": theta, "tags": {"params_from": found, "tuned": "reused"}}
    return {"key": key}


def _tune_here(cfg: dict, task, key: str, run, out: Path) -> np.ndarray:
    """Tune in this job's run: best cost per iteration as a metric history, the winner as an artifact."""
    c = cfg["controller"]
    validation = tuning.validation_task(cfg["optimiser"]["training"], cfg["seed"])
    result = tuning.tune(cfg["optimiser"], c, cfg["sensors"], task, validation, base_seed=cfg["seed"])
    run.log_history("tune_best_cost", result.history)
    run.log_metrics({"tune_evaluations": result.evaluations,
                     "tune_winner_seed": result.seed, "tune_training_pairs": task.size})
    for entry in result.per_seed:
        run.log_metrics({f"tune_seed{entry['seed']}_{k}": v for k, v in entry.items() if k != "seed"})
    run.set_tags({"tune_key": key, "tuned": "here", "tuner": cfg["optimiser"]["name"],
                  "fitness": cfg["optimiser"]["fitness"]})
    run.log_artifact(_theta_file(result.theta, out / "tuned_theta.yaml", key=key, seed=result.seed,
                                 per_seed=result.per_seed))
    pd.DataFrame(result.per_seed).to_csv(out / "tuning_seeds.csv", index=False)
    run.log_artifact(out / "tuning_seeds.csv")
    return result.theta


def _episodes(cfg: dict, arena, theta, run, out: Path, *, membership: bool = True) -> dict:
    """``episodes.count`` episodes from jittered starts with seeded noise; mean and spread logged."""
    c, s, e = cfg["controller"], cfg["sim"], cfg["episodes"]
    model = sensor_model(cfg["sensors"], noise_sd_cm=e["noise_sd_cm"])
    physics = PhysicsSettings(physics_hz=s["physics_hz"], solver_iterations=s["solver_iterations"])
    rng = np.random.default_rng(cfg["seed"])
    starts = arena_pool.jittered_starts(arena, e["count"], e["jitter_cm"], e["jitter_deg"], rng)
    policy = controllers.policy(c, arena, theta)
    rows, episodes = [], []
    for i, start in enumerate(starts):
        ep = run_episode(policy, arena, backend=s["backend"], seed=cfg["seed"] + i, dt_s=s["dt_s"], sensors=model,
                         profile=s["profile"], start=start, physics=physics)
        episodes.append(ep)
        rows.append(ep.metrics)
        ep.trajectory.to_csv(out / f"trajectory_{i}.csv", index=False)
        run.log_artifact(out / f"trajectory_{i}.csv", "trajectories")
    table = pd.DataFrame(rows)
    summary = {}
    for key in METRICS:
        values = table[key].to_numpy(dtype=float)
        summary[key] = float(np.nanmean(values)) if np.isfinite(values).any() else math.nan
        summary[f"{key}_std"] = float(np.nanstd(values)) if np.isfinite(values).any() else math.nan
    summary["episodes"] = float(len(rows))
    run.log_metrics({k: v for k, v in summary.items() if math.isfinite(v)})
    for i, m in enumerate(rows):
        run.log_metrics({f"episode_{k}": v for k, v in m.items() if math.isfinite(v)}, step=i)
    table.to_csv(out / "episodes.csv", index=False)
    run.log_artifact(out / "episodes.csv")
    _figures(c, arena, episodes, theta, run, out, membership=membership)
    _print_summary(c["label"], arena.name, s["backend"], summary)
    return summary


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a rate."""
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def _suite(cfg: dict, theta, run, out: Path) -> dict:
    """The controller over ``suite.count`` generated arenas of ``suite.level`` (kinematic, batched)."""
    from sim import rollout

    s = cfg["suite"]
    suite = arena_pool.generated(s["level"], s["count"], arena_pool.SUITE_SEED + (0 if s["level"] == "sparse" else 1))
    c = cfg["controller"]
    if c["name"] == "expert":
        rows = [dict(arena=a.name, robot=i, **run_episode(controllers.policy(c, a), a, sensors=cfg["sensors"]).metrics)
                for i, a in enumerate(suite)]
        table = pd.DataFrame(rows)
    else:
        table = rollout(controllers.policy(c, None, theta), suite, np.arange(len(suite)), sensors=cfg["sensors"],
                        seed=cfg["seed"])
    table.to_csv(out / "suite.csv", index=False)
    run.log_artifact(out / "suite.csv")
    n = len(table)
    summary = {"arenas": float(n)}
    for key in ("reached", "collided", "timeout"):
        k = int(table[key].sum())
        lo, hi = wilson(k, n)
        summary.update({f"{key}_rate": k / n, f"{key}_rate_lo": lo, f"{key}_rate_hi": hi})
    reached = table[table["reached"] == 1]
    summary["median_path_ratio"] = float(reached["path_ratio"].median()) if len(reached) else math.nan
    summary["spl"] = float(table["spl"].mean())
    run.log_metrics({k: v for k, v in summary.items() if math.isfinite(v)})
    print(f"{c['label']} on {n} {s['level']} arenas ({cfg['sensors']}): reached {summary['reached_rate']:.0%}, "
          f"collided {summary['collided_rate']:.0%}, timeout {summary['timeout_rate']:.0%}, "
          f"median path/optimal {summary['median_path_ratio']:.3f}, SPL {summary['spl']:.3f}")
    return summary


def _figures(controller: dict, arena, episodes, theta, run, out: Path, *, membership: bool) -> None:
    # Figure objects straight to Agg, no pyplot: nothing global, and a second faster
    from sim import plot_episodes

    fig = plot_episodes(arena, episodes, [controller["label"]] * len(episodes),
                        colours=[controller["colour"]] * len(episodes))
    fig.savefig(out / "trajectory.png", dpi=100)
    run.log_artifact(out / "trajectory.png")
    if theta is not None:
        run.log_artifact(_theta_file(theta, out / "theta.yaml"))
    if theta is not None and membership:
        from fuzzy import PAPER_INITIAL
        from fuzzy.plots import plot_membership

        tuned = controller["name"] != "t1sfls"  # before (Tables 2-3) and after
        fig = plot_membership(PAPER_INITIAL, theta) if tuned else plot_membership(theta, labels=("T1-SFLS", ""))
        fig.savefig(out / "membership.png", dpi=100)
        run.log_artifact(out / "membership.png")


def _print_summary(label: str, env: str, backend: str, summary: dict) -> None:
    n = int(summary["episodes"])
    print(f"{label} on {env} ({backend}, {n} episode{'s' if n > 1 else ''}):")
    for key in SUMMARY:
        spread = f" ± {summary[key + '_std']:.3g}" if n > 1 else ""
        print(f"  {key:18s} {summary[key]:.4g}{spread}")
