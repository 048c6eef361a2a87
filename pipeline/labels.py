"""What a job's MLflow run says it did: its name, its tags and its params, naming only what the job drove.

- an ``episodes`` run (``task=run``) drove the job's arena (``env``, its paper ``figure``) on the ``sim``
  backend and ``profile``;
- a ``suite`` run drove the suite's arenas on the ``sim`` backend and ``profile`` (no ``env``, no ``figure``),
  and its first ``suite.physics`` arenas under PyBullet's ``khepera_real`` (``physics_check``);
- a ``tuning`` run drove kinematic rollouts of the ideal robot: of the job's arena for a controller tuned
  in its arena (the paper's protocol: ``env`` and ``figure``), else of generated pools (neither).
"""

from __future__ import annotations

import json
import subprocess
from dataclasses import asdict

from . import tracking
from .config import Config, Task

KINDS = {Task.run: "episodes", Task.tune: "tuning", Task.suite: "suite"}
PHYSICS_CHECK = "pybullet khepera_real"  # what suite.physics drives its first arenas on


def git_commit() -> str:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=tracking.PROJECT_ROOT,
            capture_output=True,
            text=True,
            timeout=5,
        )
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def drove_job_arena(conf: Config) -> bool:
    """Whether the job drove its own arena (the ``env`` group) at all."""
    return conf.task == Task.run or (conf.task == Task.tune and conf.controller.in_arena)


def run_name(conf: Config, arena, job_num: int | None) -> str:
    """``[task ·] controller · where · backend · seed N [· #k]``."""
    where = f"{conf.suite.dir or conf.suite.scen or conf.suite.level} suite" if conf.task == Task.suite else arena.name
    if conf.task == Task.tune and not conf.controller.in_arena:
        where = "training pools"
    backend = "kinematic" if conf.task == Task.tune else conf.sim.backend
    parts = [conf.controller.label, where, backend, f"seed {conf.seed}"]
    if conf.task != Task.run:
        parts.insert(0, str(conf.task))
    if job_num is not None:
        parts.append(f"#{job_num}")
    return " · ".join(parts)


def run_tags(conf: Config, arena, *, experiment: str, sweep_id: str, overrides: str) -> dict:
    """The run's tags: what it is, what it drove, where it belongs."""
    kind = KINDS[conf.task]
    tags = {
        "kind": kind,
        "controller": conf.controller.name,
        "controller_label": conf.controller.label,
        "controller_colour": conf.controller.colour,
        "sensors": str(conf.sensors),
        "sensing": str(conf.sensing),
        "git_commit": git_commit(),
        "experiment": experiment,
        "sweep_id": sweep_id,
        "overrides": overrides,
    }
    if kind == "tuning":
        tags.update(sim="kinematic", profile="ideal")
    else:
        tags.update(sim=conf.sim.backend, profile=str(conf.sim.profile))
    if drove_job_arena(conf):
        tags.update(env=arena.name, figure=arena.figure or "")
    if kind == "suite":
        tags["suite_level"] = "dir" if conf.suite.dir else "scen" if conf.suite.scen else str(conf.suite.level)
        if conf.suite.physics:
            tags["physics_check"] = PHYSICS_CHECK
    return tags


def run_settings(conf: Config) -> dict:
    """The settings the job used, as plain JSON values, each component with the class it was built from:
    the arena only when it drove it, the suite's, episodes' or report's settings only for their task."""
    settings = {
        **asdict(conf),
        "controller": _described(conf.controller),
        "sim": _described(conf.sim),
        "optimiser": _described(conf.optimiser),
    }
    if not drove_job_arena(conf):
        del settings["env"]
    if conf.task != Task.suite:
        del settings["suite"]
    if conf.task != Task.run:
        del settings["episodes"]
    if conf.task == Task.tune:  # tuning drives kinematic rollouts: only the step of the sim group applies
        settings["sim"] = {"dt_s": conf.sim.dt_s}
    del settings["report"], settings["export"]
    return plain(settings)


def plain(settings: dict) -> dict:
    """Settings as plain JSON values (choices as their strings), for params and YAML."""
    return json.loads(json.dumps(settings))


def _described(component) -> dict:
    """A built component's settings for params and config.yaml, with the class it was built from."""
    cls = type(component)
    return {"_target_": f"{cls.__module__}.{cls.__qualname__}", **asdict(component)}
