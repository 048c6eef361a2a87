"""Structured-config schemas: one dataclass per config group, stored in Hydra's ConfigStore.

Hydra checks every key and type against these when it composes the config,
so a misspelt key or a wrong type fails at start with Hydra's own message
naming the key.  Checks across fields (bounds, sizes, choices) are in
:func:`pipeline.checks.check_config`, which runs before any MLflow run exists.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, List, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING


@dataclass
class ControllerConf:
    """Which policy drives the robot.

    ``name``: t1sfls (Tables 2-3), fwdo (tuned here, or reused), fwdo_paper
    (Tables 4-5 as published), faisal2013 / cherroun2013 (re-implementations
    of the paper's references [23] / [24]), expert (knows the map).
    """

    name: str = MISSING
    label: str = MISSING  # in tables and plots
    colour: str = "black"
    gain_per_rad: float = 2.0  # the navigator's goal-tracking gain
    defuzz: str = "weighted_average"
    and_op: str = "min"
    params_from: Optional[str] = None  # an MLflow run id whose tuned parameters to use (fwdo)


@dataclass
class EnvConf:
    """An arena in the format of DESIGN section 4 (cm, s, degrees); ``sim.load_env`` checks it."""

    name: str = MISSING
    figure: Optional[str] = None
    arena: Any = MISSING
    start: Any = MISSING
    goal: Any = MISSING
    obstacles: List[Any] = field(default_factory=list)
    moving: List[Any] = field(default_factory=list)
    max_time_s: float = 60.0


@dataclass
class SimConf:
    """The backend of the evaluation episodes (tuning always runs kinematic)."""

    backend: str = MISSING  # kinematic | pybullet
    profile: str = "ideal"  # ideal | khepera_real
    dt_s: float = 0.1
    physics_hz: float = 240.0
    solver_iterations: int = 10


@dataclass
class TrainingConf:
    """Where candidates are scored: named arenas plus generated ones, each from jittered starts."""

    arenas: List[str] = field(default_factory=lambda: ["walls", "obstacles"])
    sparse: int = 2  # generated arenas per level
    dense: int = 0
    starts_per_arena: int = 2
    jitter_cm: float = 5.0
    jitter_deg: float = 15.0
    max_time_s: float = 40.0
    validation_sparse: int = 0  # the validation pool that picks among WDO seeds
    validation_dense: int = 0


@dataclass
class BoundsConf:
    """Search bounds [low, high] of each parameter kind (DESIGN section 2 by default)."""

    input_a: List[float] = field(default_factory=lambda: [30.0, 65.0])
    input_b: List[float] = field(default_factory=lambda: [1.0, 3.5])
    input_c: List[float] = field(default_factory=lambda: [20.0, 150.0])
    output_a: List[float] = field(default_factory=lambda: [2.0, 5.0])
    output_b: List[float] = field(default_factory=lambda: [1.0, 3.5])
    output_c: List[float] = field(default_factory=lambda: [6.7, 16.7])


@dataclass
class OptimiserConf:
    """The tuner, its budget and its fitness.

    ``name``: wdo, or pymoo's pso, ga, de, cmaes.  ``fitness``: rollout
    (closed-loop episodes scored directly) or crmse (the paper's equations
    21-22 against expert labels).  Budget: ``pop_size`` x (``max_iter`` + 1)
    evaluations per seed, for every tuner.
    """

    name: str = MISSING
    pop_size: int = 10
    max_iter: int = 10
    seeds: List[int] = field(default_factory=lambda: [0])
    fitness: str = "rollout"
    failure_penalty: float = 20.0
    dagger_rounds: int = 0  # crmse only: label the states the candidates visit, this many times
    RT: float = 3.0
    g: float = 0.2
    alpha: float = 0.4
    c: float = 0.4
    u_max: float = 0.3
    bounds: BoundsConf = field(default_factory=BoundsConf)
    training: TrainingConf = field(default_factory=TrainingConf)


@dataclass
class TrackingConf:
    uri: Optional[str] = None  # default: sqlite:///<project>/outputs/mlflow.db, or MLFLOW_TRACKING_URI
    experiment: str = "fuzzy-wdo"


@dataclass
class EpisodesConf:
    """The evaluation episodes of one job: ``count`` seeds from ``seed``, jittered starts, sensor noise."""

    count: int = 1
    jitter_cm: float = 0.0
    jitter_deg: float = 0.0
    noise_sd_cm: float = 0.0


@dataclass
class SuiteConf:
    """``task=suite``: the controller over generated arenas held out from tuning and validation."""

    level: str = "sparse"  # sparse | dense
    count: int = 50


@dataclass
class ReportConf:
    out_dir: str = "outputs/report"
    sweep: Optional[str] = None  # report only this sweep id (default: the newest per table)


@dataclass
class Config:
    task: str = "run"  # run | tune | suite | report
    seed: int = 0
    sensors: str = "groups"  # groups | narrow | paper_literal
    table: Optional[str] = None  # the paper table or figure a job contributes to (set by experiments)
    controller: ControllerConf = MISSING
    env: EnvConf = MISSING
    sim: SimConf = MISSING
    optimiser: OptimiserConf = MISSING
    episodes: EpisodesConf = field(default_factory=EpisodesConf)
    tracking: TrackingConf = field(default_factory=TrackingConf)
    suite: SuiteConf = field(default_factory=SuiteConf)
    report: ReportConf = field(default_factory=ReportConf)


def register() -> None:
    """Put the root schema in Hydra's ConfigStore (idempotent); it types every group's node."""
    ConfigStore.instance().store(name="schema", node=Config)
