"""One Hydra job: open its MLflow run, tune or reuse, run the episodes or the suite, log everything."""

from __future__ import annotations

import fcntl
import math
import tempfile
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from sim import METRICS, benchmark_arenas, drive_suite, jittered_starts, suite_arenas, suite_outcomes
from sim.benchmark import physics_check

from . import arenas as arena_pool
from . import labels, phases, progress, tracking, tuning
from .callbacks import SIZE_FILE, job_overrides
from .config import Config, Task
from .errors import ConfigError
from .simulators import PyBullet

SUMMARY = ("reached", "collided", "timeout", "path_length_cm", "time_s", "path_ratio", "spl", "min_clearance_cm")
THETA_FILE = "tuned_theta.yaml"  # a tuning run's winner, in its controller's theta_text format


@dataclass(frozen=True)
class JobContext:
    """Where a job runs: its sweep (None for a single job), its experiment file, Hydra's config directories."""

    sweep_dir: Path | None = None
    job_num: int | None = None
    experiment: str | None = None
    conf_dirs: tuple = (arena_pool.CONF_DIR,)
    output_dir: Path | None = None  # the job's folder (Hydra's); None: a new temporary one
    overrides: tuple = ()  # the job's command-line overrides (in a sweep: what tells it apart)


@dataclass
class Source:
    """Where a job's fuzzy parameters come from: known (``theta``, None for other policies) or tuned here (``key``)."""

    theta: np.ndarray | None = None
    tags: dict | None = None
    key: str | None = None


@dataclass(frozen=True)
class Plan:
    """What a job will do, settled before any run exists (a bad setting is a ConfigError here)."""

    tunable: bool
    tuning_conf: object  # the TuningConf its controller tunes with
    task: object = None  # the tuning's training task, when the job tunes or may
    suite: list | None = None  # task=suite: its arenas


def run_job(conf: Config, ctx: JobContext = JobContext()) -> dict:
    """Run one job; returns its summary metrics.  Raises ConfigError for user errors before any run exists,
    TrackingError when the store cannot be reached (before) or fails (after the job, its folder complete)."""
    if conf.task == Task.sync:
        return _sync(conf)
    if dropped := tuning.drop_stale_kernel_caches():
        print(f"removed {dropped} numba cache files older than the source: the kernels compile again")
    arena = arena_pool.job_arena(conf.env)
    if conf.task == Task.export_map:
        return _export_map(conf, arena)
    if conf.task == Task.report:
        from .report import build_report

        return build_report(conf)
    plan = _plan(conf, arena, ctx)
    uri = tracking.tracking_uri(conf.tracking.uri)
    tracking.check_store(uri)
    parent = None
    if ctx.sweep_dir is not None and (ctx.sweep_dir / tracking.PARENT_FILE).exists():
        parent = (ctx.sweep_dir / tracking.PARENT_FILE).read_text().strip()
    overrides = job_overrides(ctx.overrides)
    if conf.resume:
        with tracking.reaching(uri):
            done = _finished_in_sweep(conf.resume, parent, overrides, uri)
        if done is not None:
            print(f"already FINISHED in sweep {conf.resume}: run {done.info.run_id} ({done.info.run_name}); skipped")
            return dict(done.data.metrics)
    out = ctx.output_dir or Path(tempfile.mkdtemp(prefix="pipeline-"))
    out.mkdir(parents=True, exist_ok=True)
    with tracking.reaching(uri):
        source = _source(conf, plan.tuning_conf, plan.task, uri, out) if plan.tunable else Source()
    held = ExitStack()  # a job that tunes holds its key's lock until its winner is logged
    source = held.enter_context(_turn_to_tune(conf, source, uri, out))
    if source.key is None:
        held.close()
    if plan.tunable:  # labelled with the tuner that made its parameters: Fuzzy-PSO, ...
        tuner = conf.optimiser.label if source.key else (source.tags or {}).get("tuner_label")
        conf = replace(conf, controller=conf.controller.labelled_for(tuner))
    name = labels.run_name(conf, arena, ctx.job_num)
    sweep_id = conf.resume or (ctx.sweep_dir.name if ctx.sweep_dir else "")
    tags = labels.run_tags(conf, arena, experiment=ctx.experiment or "", sweep_id=sweep_id, overrides=overrides)
    run_kw = dict(run_name=name, tags=tags, folder=out, parent_run_id=parent)
    with held, tracking.JobRun(uri, conf.tracking.experiment, **run_kw) as run:
        print(f"{_place(ctx)}run {run.run_id} ({name}), its files in {out}")
        summary = _in_run(conf, plan, source, held, arena, run, out, animate_default=ctx.sweep_dir is None)
    print(f"run {run.run_id} FINISHED in {uri}; to see it: {tracking.how_to_open(uri, run.experiment_id, run.run_id)}")
    return summary


def _plan(conf: Config, arena, ctx: JobContext) -> Plan:
    """Check the job's settings and load what it needs before any run exists."""
    controller = conf.controller
    controller.check_step(conf.sim.dt_s)
    if conf.task == Task.suite and conf.suite.physics:  # its physics check runs PyBullet at the job's step
        PyBullet(dt_s=conf.sim.dt_s)
    tunable = hasattr(controller, "search_space")
    if conf.task == Task.tune and not tunable:
        raise ConfigError(f"task=tune needs a tunable controller; controller {controller.name!r} has no parameters")
    tuning_conf = controller.tuning_for(conf.tuning) if tunable else conf.tuning
    task = None
    if conf.task == Task.tune or (tunable and controller.tuned):
        dt_s = conf.sim.dt_s
        if controller.in_arena:
            task = tuning.arena_task(arena, tuning_conf.training, conf.seed, dt_s=dt_s)
        else:
            task = tuning.training_task(tuning_conf.training, conf.seed, ctx.conf_dirs, dt_s=dt_s)
    suite = None
    if conf.task == Task.suite:  # loaded before any run exists: a bad arena file is a config error
        s = conf.suite
        if s.dir:
            suite = arena_pool.folder_suite(s.dir)
        elif s.scen:
            suite = arena_pool.scenario_suite(s.scen, s.cell_cm, s.count)
        else:
            held_out = benchmark_arenas if s.benchmark else suite_arenas
            what = f"checking {s.level}'s held-out arenas with the oracle (once; then cached)"
            with progress.bar(s.count, what, unit=" arenas") as checked:
                suite = held_out(s.level, s.count, on_check=lambda i: checked.update(1))
        if s.max_time_s is not None:
            suite = [replace(a, max_time_s=min(a.max_time_s, s.max_time_s)) for a in suite]
    return Plan(tunable, tuning_conf, task, suite)


def _in_run(conf: Config, plan: Plan, source: Source, held: ExitStack, arena, run, out: Path, *, animate_default):
    """Inside the job's open run: its settings, its parameters (tuned here or not), then what the task does."""
    settings = labels.run_settings(conf)
    run.log_params(tracking.flatten(settings))
    (out / "config.yaml").write_text(yaml.safe_dump(settings, sort_keys=False))
    run.log_artifact(out / "config.yaml")
    controller = conf.controller
    if source.key is not None:
        print(f"tuning {controller.label} (key {source.key}; none with this key in the store yet)")
        theta = _tune_here(conf, plan.tuning_conf, plan.task, source.key, run, out)
        held.close()
    else:
        theta = source.theta
        run.set_tags(source.tags or {})
    if theta is not None:  # as params too, so that MLflow's compare view can set runs side by side
        run.log_params({f"theta.{k}": repr(float(v)) for k, v in zip(controller.theta_names(), theta)})
    if conf.task == Task.tune:
        return {"tuned": 1.0}
    if conf.task == Task.suite:
        return _suite(conf, plan.suite, theta, run, out)
    # the membership figure belongs to the run that made the parameters (a reused run links it)
    animate = conf.animation if conf.animation is not None else animate_default
    return _episodes(conf, arena, theta, run, out, membership=not source.tags, animate=animate)


def _place(ctx: JobContext) -> str:
    """``[k/N] `` for the k-th job of a sweep of N (its progress), else nothing."""
    if ctx.job_num is None or ctx.sweep_dir is None:
        return ""
    size = ctx.sweep_dir / SIZE_FILE
    return f"[{ctx.job_num + 1}/{size.read_text().strip() if size.exists() else '?'}] "


def _finished_in_sweep(sweep_id: str, parent: str | None, overrides: str, uri: str):
    """The FINISHED run of this job (the same overrides) in the sweep being resumed, or None."""
    if parent is None:
        raise ConfigError(f"resume={sweep_id}: no sweep {sweep_id} in {uri} (resume reruns a sweep: with -m)")
    c = tracking.client(uri)
    runs = c.search_runs(
        [c.get_run(parent).info.experiment_id],
        filter_string=f"tags.mlflow.parentRunId = '{parent}' and attributes.status = 'FINISHED'",
        max_results=5000,
    )
    return next((r for r in runs if r.data.tags.get("overrides") == overrides), None)


def _export_map(conf: Config, arena) -> dict:
    """``task=export_map export.out=DIR``: the job's arena as a ROS map pair and an arena file naming it."""
    from sim.maps import export_arena

    if not conf.export.out:
        raise ConfigError("task=export_map needs export.out=<a folder for the map>")
    try:
        map_path, arena_path = export_arena(arena, Path(conf.export.out), conf.export.cell_cm)
    except ValueError as error:
        raise ConfigError(f"export.{error}") from None
    print(f"wrote {map_path} (and its image) and {arena_path}; the arena file drives it: suite.dir={arena_path.parent}")
    return {"exported": 1.0}


def _sync(conf: Config) -> dict:
    """``task=sync run_dir=...``: log what a job's folder holds and its store has not got."""
    if not conf.run_dir:
        raise ConfigError("task=sync needs run_dir=<a job's output folder>")
    uri, experiment, run_id, sent = tracking.sync(Path(conf.run_dir))
    how = tracking.how_to_open(uri, experiment, run_id)
    print(f"synced {sent} entries of run {run_id} into {uri}; to see it: {how}")
    return {"synced": float(sent)}


def _load_theta(controller, path: Path) -> np.ndarray:
    try:
        return controller.theta_from_file(path)
    except ValueError as error:
        raise ConfigError(f"{path.name}: {error}") from None


def _source(conf: Config, tuning_conf, task, uri: str, out: Path) -> Source:
    """Where this job's fuzzy parameters come from, decided before its run exists (user errors first)."""
    c = conf.controller
    if conf.task != Task.tune and c.params_from:
        try:
            path = tracking.download(uri, c.params_from, THETA_FILE, out / "given")
        except Exception as error:  # noqa: BLE001 - MLflow raises several kinds here
            first = str(error).splitlines()[0] if str(error) else type(error).__name__
            raise ConfigError(f"controller.params_from={c.params_from}: no tuned parameters there ({first})") from None
        with tracking.reaching(uri):
            given = tracking.client(uri).get_run(c.params_from).data.tags
        tags = {"params_from": c.params_from, "tuned": "given"}
        tags.update({k: given[k] for k in ("tuner", "tuner_label") if k in given})
        return Source(_load_theta(c, path), tags)
    if conf.task != Task.tune and not c.tuned:
        return Source(c.preset(), {})
    key = tuning.tune_key(tuning_conf, conf.optimiser, c.tuning_settings(), conf.sensing_key(), conf.seed, task)
    return Source(key=key)  # reused or tuned: _turn_to_tune decides, holding the key's lock


def _reused(conf: Config, key: str, uri: str, out: Path) -> Source | None:
    """The parameters of the newest run that tuned ``key`` (finished, or still running its episodes), or None."""
    found = tracking.newest_run_with_tag(uri, conf.tracking.experiment, "tune_key", key)
    if found is None:
        return None
    theta = _load_theta(conf.controller, tracking.download(uri, found, THETA_FILE, out / "reused"))
    print(f"reusing the tuning of run {found} (the same key {key}: same settings, arenas, code)")
    tags = {"params_from": found, "tuned": "reused"}
    return Source(theta, {**tags, "tuner": conf.optimiser.name, "tuner_label": conf.optimiser.label})


@contextmanager
def _turn_to_tune(conf: Config, source: Source, uri: str, out: Path):
    """One job of a machine tunes a key at a time: wait for ``source.key``'s lock (an OS file lock in the
    checkpoints folder, freed when its process ends however it ends), then yield what to do now: reuse the
    tuning of a run with the key (made earlier or meanwhile), or tune (``source`` itself).  A source with no
    key passes through.

    Once the lock is left normally a run carries the key and the file goes (a job that fails keeps it: the
    next to take it may have to tune)."""
    if source.key is None:
        yield source
        return
    path = Path(conf.checkpoints) / f"{source.key}.lock"
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            print(f"waiting for another job tuning key {source.key} on this machine")
            fcntl.flock(lock, fcntl.LOCK_EX)
        if conf.task != Task.tune:
            with tracking.reaching(uri):
                source = _reused(conf, source.key, uri, out) or source
        yield source
        path.unlink(missing_ok=True)


def _tune_here(conf: Config, tuning_conf, task, key: str, run, out: Path) -> np.ndarray:
    """Tune in this job's run: best cost per iteration as a metric history, the winner as an artifact."""
    training = tuning_conf.training
    validation = None if conf.controller.in_arena else tuning.validation_task(training, conf.seed, dt_s=task.dt_s)
    result = tuning.tune(
        tuning_conf,
        conf.optimiser,
        conf.controller,
        conf.sensor_model(),
        task,
        validation,
        base_seed=conf.seed,
        threads=conf.threads,
        checkpoints=Path(conf.checkpoints) / key,
    )
    dim = len(conf.controller.search_space(tuning_conf)[0])
    used = conf.optimiser.run_settings(tuning_conf.evaluations_per_seed, tuning_conf.pop_size, dim)
    run.log_params({f"optimiser.run.{k}": str(v) for k, v in used.items()})  # a library algorithm's own settings
    run.log_steps([{"tune_best_cost": cost} for cost in result.history])
    for entry, history in zip(result.per_seed, result.histories):  # the spread of every seed's convergence
        run.log_steps([{f"tune_seed{entry['seed']}_best_cost": cost} for cost in history])
    run.log_metrics(
        {"tune_evaluations": result.evaluations, "tune_winner_seed": result.seed, "tune_training_pairs": task.size}
        | ({} if validation is None else {"tune_validation_pairs": validation.size})
    )
    for entry in result.per_seed:
        run.log_metrics({f"tune_seed{entry['seed']}_{k}": v for k, v in entry.items() if k != "seed"})
    if result.start is not None:
        run.log_metrics(
            {f"tune_start_{k}": v for k, v in result.start.items()} | {"tune_kept_start": float(result.kept_start)}
        )
    if result.kept_start:
        print("no tuned seed beat the untuned start on the validation pool: the start is the tuning's result")
    (out / THETA_FILE).write_text(conf.controller.theta_text(result.theta))
    run.log_artifact(out / THETA_FILE)
    pd.DataFrame(result.per_seed).to_csv(out / "tuning_seeds.csv", index=False)
    run.log_artifact(out / "tuning_seeds.csv")
    # the key last: other jobs reuse this run (still running its episodes) once it carries the key
    run.set_tags(
        {
            "tune_key": key,
            "tuned": "here",
            "tuner": conf.optimiser.name,
            "tuner_label": conf.optimiser.label,
            "fitness": str(conf.tuning.fitness),
        }
    )
    return result.theta


def _episodes(conf: Config, arena, theta, run, out: Path, *, membership: bool, animate: bool) -> dict:
    """``episodes.count`` episodes from jittered starts with seeded noise; mean and spread logged."""
    phases.enter("episodes")
    e = conf.episodes
    model = conf.sensor_model(noise_sd_cm=e.noise_sd_cm)
    rng = np.random.default_rng(conf.seed)
    starts = jittered_starts(arena, e.count, e.jitter_cm, e.jitter_deg, rng)
    policy = conf.controller.policy(arena, theta, conf.sim.dt_s)
    rows, episodes = [], []
    for i, start in enumerate(starts):
        ep = conf.sim.episode(policy, arena, seed=conf.seed + i, start=start, sensors=model)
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
    if e.held_out:
        summary.update(_held_out(conf, theta, e.held_out))
    run.log_metrics({k: v for k, v in summary.items() if math.isfinite(v)})
    run.log_steps([{f"episode_{k}": v for k, v in m.items() if math.isfinite(v)} for m in rows])
    table.to_csv(out / "episodes.csv", index=False)
    run.log_artifact(out / "episodes.csv")
    if conf.figures:
        _figures(conf.controller, arena, episodes, theta, run, out, membership=membership)
    if animate:
        from sim.animation import animate_episode

        phases.enter("gif")
        title = f"{conf.controller.label} in {arena.name} ({conf.sim.backend})"
        part = animate_episode(arena, episodes[0].trajectory, out / ".episode.part.gif", sensors=model, title=title)
        run.log_artifact(part.replace(out / "episode.gif"))  # seconds of writing: a kill leaves no GIF cut short
    _print_summary(conf.controller.label, arena.name, conf.sim.backend, summary)
    return summary


def _held_out(conf: Config, theta, n: int) -> dict:
    """The controller over the held-out benchmark's first ``n`` sparse and ``n`` dense arenas (kinematic)."""
    arenas = benchmark_arenas("sparse", n) + benchmark_arenas("dense", n)
    table = _drive_all(conf, arenas, theta, backend=False)
    return {f"held_out_{key}_rate": float(table[key].mean()) for key in ("reached", "collided")}


def _drive_all(conf: Config, arenas, theta, *, backend: bool = True) -> pd.DataFrame:
    """One episode per arena from its start (``sim.drive_suite``) at the job's step and sensors, on the job's
    backend and profile (``backend=False``: kinematic and ideal), with a bar of the arenas done on a terminal."""
    c, dt, sim = conf.controller, conf.sim.dt_s, conf.sim
    on = dict(backend=sim.backend, profile=str(sim.profile), physics=sim.physics()) if backend else {}
    reached = []
    with progress.bar(len(arenas), f"{c.label} on {len(arenas)} arenas", unit=" arenas") as arenas_done:

        def on_episode(row) -> None:
            reached.append(row["reached"])
            arenas_done.set_postfix(reached=f"{sum(reached) / len(reached):.0%}", refresh=False)
            arenas_done.update(1)

        return drive_suite(
            lambda arena: c.policy(arena, theta, dt),
            arenas,
            per_arena=c.needs_map,
            dt_s=dt,
            sensors=conf.sensor_model(),
            seed=conf.seed,
            threads=conf.threads,
            on_episode=on_episode,
            **on,
        )


def _suite(conf: Config, suite, theta, run, out: Path) -> dict:
    """The controller over the suite's arenas on the job's backend (kinematic: batched)."""
    phases.enter("episodes")
    s, c = conf.suite, conf.controller
    table = _drive_all(conf, suite, theta)
    table.to_csv(out / "suite.csv", index=False)
    run.log_artifact(out / "suite.csv")
    summary = suite_outcomes(table)
    n = len(table)
    # the first arena's trajectory, for the report's figure of every controller in one arena per level
    first = conf.sim.episode(
        c.policy(suite[0], theta, conf.sim.dt_s), suite[0], seed=conf.seed, start=None, sensors=conf.sensor_model()
    )
    first.trajectory.to_csv(out / "trajectory_0.csv", index=False)
    run.log_artifact(out / "trajectory_0.csv")
    if s.physics:
        summary.update(_physics_check(conf, suite[: s.physics], theta, run, out))
    run.log_metrics({k: v for k, v in summary.items() if math.isfinite(v)})
    print(
        f"{c.label} on {n} {s.dir or s.scen or s.level} arenas ({conf.sim.backend}, {conf.sensors}): "
        f"reached {summary['reached_rate']:.0%}, "
        f"collided {summary['collided_rate']:.0%}, timeout {summary['timeout_rate']:.0%} "
        f"(trapped {summary['trapped_rate']:.0%}), gave up {summary['gave_up_rate']:.0%}, "
        f"median path/optimal {summary['median_path_ratio']:.3f}, SPL {summary['spl']:.3f}"
    )
    return summary


def _physics_check(conf: Config, arenas, theta, run, out: Path) -> dict:
    """The controller under PyBullet with the ``khepera_real`` profile on ``arenas`` (``sim.physics_check``)."""
    c, dt_s = conf.controller, conf.sim.dt_s
    table, summary = physics_check(
        lambda arena: c.policy(arena, theta, dt_s), arenas, dt_s=dt_s, sensors=conf.sensor_model(), seed=conf.seed
    )
    table.to_csv(out / "physics.csv", index=False)
    run.log_artifact(out / "physics.csv")
    n, reached = len(table), summary["physics_reached_rate"]
    print(f"{c.label} under PyBullet (khepera_real) on {n} of them: reached {reached:.0%}")
    return summary


def _figures(controller, arena, episodes, theta, run, out: Path, *, membership: bool) -> None:
    from sim import plot_episodes

    fig = plot_episodes(
        arena, episodes, [controller.label] * len(episodes), colours=[controller.colour] * len(episodes)
    )
    fig.savefig(out / "trajectory.png", dpi=100)
    run.log_artifact(out / "trajectory.png")
    if theta is None:
        return
    from fuzzy import PAPER_INITIAL

    (out / "theta.yaml").write_text(controller.theta_text(theta))
    run.log_artifact(out / "theta.yaml")
    if membership and hasattr(controller, "fuzzy_figures"):
        for path in controller.fuzzy_figures(theta, out):
            run.log_artifact(path)
    if membership and hasattr(controller, "navigator_settings"):
        from fuzzy.plots import plot_membership

        untuned = np.array_equal(theta, PAPER_INITIAL)  # else before (Tables 2-3) and after
        fig = (
            plot_membership(theta, labels=(controller.label, "")) if untuned else plot_membership(PAPER_INITIAL, theta)
        )
        fig.savefig(out / "membership.png", dpi=100)
        run.log_artifact(out / "membership.png")


def _print_summary(label: str, env: str, backend: str, summary: dict) -> None:
    n = int(summary["episodes"])
    print(f"{label} on {env} ({backend}, {n} episode{'s' if n > 1 else ''}):")
    for key in SUMMARY:
        if not math.isfinite(summary[key]):  # path_ratio with no episode reaching the goal
            continue
        spread = f" ± {summary[key + '_std']:.3g}" if n > 1 else ""
        print(f"  {key:18s} {summary[key]:.4g}{spread}")
