"""The job's typed config: the root schema, and :func:`build` for the components.

Hydra composes ``conf/``; :func:`load` turns the result into these dataclasses
with ``OmegaConf.to_object``.  Each option of the ``controller``, ``sim`` and
``optimiser`` groups names its class by ``_target_``: an option of a class in
the pipeline through its schema (``pipeline.schemas``, every field typed and
overridable), any other in its own file.  :func:`build` types the fields against
that class and makes it with ``hydra.utils.instantiate``, so adding an option
is a config file plus a class, in any package.  Choices are ``StrEnum``s made from the core packages' own tuples.
Every check raises :class:`ConfigError` with one line naming the setting.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, is_dataclass
from enum import StrEnum
from typing import Any, List, Optional

from hydra.errors import InstantiationException
from hydra.utils import get_class, instantiate
from omegaconf import MISSING, DictConfig, OmegaConf, open_dict
from omegaconf.errors import OmegaConfBaseException

from fuzzy.params import INPUT_BOUNDS, OUTPUT_BOUNDS
from sim import BENCHMARK_SIZE, LEVELS, SENSINGS, SENSOR_MODELS, SensorModel, sensor_model

from .errors import ConfigError, at_least, positive

TASKS = {  # task=...: what each does, in a line (python -m pipeline --help lists them)
    "run": "drive the controller's episodes in env (tuning it first when it is tuned and the store has no winner yet)",
    "tune": "tune the controller and log its winner, driving nothing",
    "suite": "drive the controller over a level's held-out arenas (suite.level), a folder of arena files or a scenario",
    "report": "build the tables and figures from the store's finished runs into outputs/report",
    "sync": "log what a job's folder (run_dir=...) holds and its store has not got, as after a store fault",
    "export_map": "write the job's arena as a ROS map pair and an arena file naming it (export.out=...)",
}
Task = StrEnum("Task", list(TASKS))
Sensors = StrEnum("Sensors", list(SENSOR_MODELS))
Sensing = StrEnum("Sensing", list(SENSINGS))
Fitness = StrEnum("Fitness", ["rollout", "crmse"])
Level = StrEnum("Level", list(LEVELS))
COMPONENTS = ("controller", "sim", "optimiser")  # the groups whose options name their class by _target_


@dataclass
class EnvConf:
    """An arena in the format of docs/simulation.md (cm, s, degrees); ``sim.load_env`` checks it.  ``map``
    (docs/maps.md) is relative to ``conf/env``."""

    name: str = MISSING
    figure: Optional[str] = None
    arena: Any = None  # required unless a map gives the size
    map: Optional[str] = None
    map_unknown: Optional[str] = None
    cell_cm: Optional[float] = None
    start: Any = MISSING
    goal: Any = MISSING
    obstacles: List[Any] = field(default_factory=list)
    moving: List[Any] = field(default_factory=list)
    max_time_s: float = 60.0


@dataclass
class EpisodesConf:
    """The evaluation episodes of one job: ``count`` seeds from ``seed``, jittered starts, sensor noise.
    ``held_out``: also drive the controller over that many of the held-out benchmark's sparse and of its
    dense arenas (kinematic; what its tuning does beyond the job's arena)."""

    count: int = 1
    jitter_cm: float = 0.0
    jitter_deg: float = 0.0
    noise_sd_cm: float = 0.0
    held_out: int = 0

    def __post_init__(self):
        at_least("episodes.count", self.count, 1)
        at_least("episodes.held_out", self.held_out, 0)
        if self.held_out > BENCHMARK_SIZE:
            raise ConfigError(f"episodes.held_out must be <= {BENCHMARK_SIZE}, got {self.held_out}")
        for key in ("jitter_cm", "jitter_deg", "noise_sd_cm"):
            positive(f"episodes.{key}", getattr(self, key), zero_ok=True)


@dataclass
class TrainingConf:
    """Where candidates are scored: named arenas plus generated ones, each from jittered starts."""

    arenas: List[str] = field(default_factory=lambda: ["walls", "obstacles"])
    sparse: int = 2  # generated arenas per level
    dense: int = 0
    cluttered: int = 0
    trap: int = 0
    moving: int = 0
    narrow: int = 0
    office: int = 0
    crowd: int = 0
    starts_per_arena: int = 2
    jitter_cm: float = 5.0
    jitter_deg: float = 15.0
    max_time_s: float = 40.0
    validation_sparse: int = 0  # the validation pool that picks among the tuner's seeds
    validation_dense: int = 0
    validation_cluttered: int = 0
    validation_trap: int = 0
    validation_moving: int = 0
    validation_narrow: int = 0
    validation_office: int = 0
    validation_crowd: int = 0

    def __post_init__(self):
        for key in (*LEVELS, *(f"validation_{level}" for level in LEVELS)):
            at_least(f"tuning.training.{key}", getattr(self, key), 0)
        at_least("tuning.training.starts_per_arena", self.starts_per_arena, 1)
        for key in ("jitter_cm", "jitter_deg"):
            positive(f"tuning.training.{key}", getattr(self, key), zero_ok=True)
        positive("tuning.training.max_time_s", self.max_time_s)


@dataclass
class BoundsConf:
    """Search bounds (a, b, c) of the inputs' and the outputs' membership functions, alike for every term."""

    input_low: List[float] = field(default_factory=lambda: list(INPUT_BOUNDS[0]))
    input_high: List[float] = field(default_factory=lambda: list(INPUT_BOUNDS[1]))
    output_low: List[float] = field(default_factory=lambda: list(OUTPUT_BOUNDS[0]))
    output_high: List[float] = field(default_factory=lambda: list(OUTPUT_BOUNDS[1]))

    def __post_init__(self):
        self.vectors()  # bad bounds fail here, before any run exists

    def vectors(self):
        """(lower, upper), each (30,), in the parameter layout of ``fuzzy.params``."""
        from fuzzy.params import bounds

        for key in ("input_low", "input_high", "output_low", "output_high"):
            if len(getattr(self, key)) != 3:
                raise ConfigError(f"tuning.bounds.{key} must be [a, b, c], got {getattr(self, key)!r}")
        try:
            return bounds((self.input_low, self.input_high), (self.output_low, self.output_high))
        except ValueError as error:
            raise ConfigError(f"tuning.bounds: {error}") from None


@dataclass
class FusionBudget:
    """How the fusion navigator is tuned (it has more parameters than the T1-SFLS): its budget and its pools,
    ``training_per_level`` arenas of every trained benchmark level (``sim.levels.Level.trained``; plus
    ``training.arenas``) and ``validation_per_level`` of each for the winner of ``seeds`` (no worse than the
    start on any level:
    ``tuning.every_level``), ``max_time_s`` each; a collision costs ``collision_penalty`` (a time-out
    ``tuning.failure_penalty``)."""

    pop_size: int = 20
    max_iter: int = 15
    seeds: List[int] = field(default_factory=lambda: [0])  # seeds 10 and 20 lost to 0 on validation: 2/3 of the time
    training_per_level: int = 32
    validation_per_level: int = 100
    max_time_s: float = 60.0
    collision_penalty: float = 40.0
    worst_level: bool = True  # tune the worst level's cost over the start's (tuning.worst_level)

    def __post_init__(self):
        at_least("tuning.fusion.pop_size", self.pop_size, 2)
        at_least("tuning.fusion.max_iter", self.max_iter, 1)
        at_least("tuning.fusion.training_per_level", self.training_per_level, 0)
        at_least("tuning.fusion.validation_per_level", self.validation_per_level, 0)
        if not self.seeds:
            raise ConfigError("tuning.fusion.seeds must list at least one seed")
        positive("tuning.fusion.max_time_s", self.max_time_s)
        positive("tuning.fusion.collision_penalty", self.collision_penalty)


@dataclass
class TuningConf:
    """The budget, fitness and training task every tuner (the ``optimiser`` group) gets alike.

    Budget: ``pop_size`` x (``max_iter`` + 1) evaluations per seed.  ``fitness``:
    rollout (closed-loop episodes scored directly) or crmse (the paper's
    equations 21-22 against expert labels).
    """

    pop_size: int = 10
    max_iter: int = 8
    seeds: List[int] = field(default_factory=lambda: [0])  # offsets to the job's seed
    fitness: Fitness = Fitness.rollout
    failure_penalty: float = 20.0
    collision_penalty: Optional[float] = None  # a collision's cost (rollout); default the failure penalty
    dagger_rounds: int = 0  # crmse only: label the states the candidates visit, this many times
    every_level: bool = False  # a seed must be no worse than the untuned start on every level of the validation pool
    worst_level: bool = False  # rollout: a candidate costs its worst training level's mean cost over the start's
    checkpoint_every: int = 5  # iterations between a tuning's checkpoints (the same command resumes from one)
    bounds: BoundsConf = field(default_factory=BoundsConf)
    training: TrainingConf = field(default_factory=TrainingConf)
    fusion: FusionBudget = field(default_factory=FusionBudget)

    def __post_init__(self):
        at_least("tuning.pop_size", self.pop_size, 2)
        at_least("tuning.max_iter", self.max_iter, 1)
        at_least("tuning.dagger_rounds", self.dagger_rounds, 0)
        at_least("tuning.checkpoint_every", self.checkpoint_every, 1)
        if not self.seeds:
            raise ConfigError("tuning.seeds must list at least one seed")
        positive("tuning.failure_penalty", self.failure_penalty)
        if self.collision_penalty is not None:
            positive("tuning.collision_penalty", self.collision_penalty)
        if self.worst_level and self.fitness != Fitness.rollout:
            raise ConfigError(
                "tuning.worst_level compares rollout costs level by level: it needs tuning.fitness=rollout"
            )

    @property
    def evaluations_per_seed(self) -> int:
        return self.pop_size * (self.max_iter + 1)


@dataclass
class TrackingConf:
    uri: Optional[str] = None  # default: MLFLOW_TRACKING_URI, else sqlite:///<project>/outputs/mlflow.db
    experiment: str = "fuzzy-wdo"


@dataclass
class SuiteConf:
    """``task=suite``: the controller over generated arenas held out from tuning and validation, over every
    arena file in the folder ``dir`` (then ``level`` and ``count`` are not used), or over the first ``count``
    scenarios of the MovingAI file ``scen`` (its map's cells of ``cell_cm``).  ``benchmark``: the held-out
    benchmark's first ``count`` arenas for every level (sparse and dense too); ``physics``: also drive the
    first that many arenas under PyBullet with the ``khepera_real`` profile.  ``max_time_s``: at most this
    long per episode (default each arena's own limit), for quick checks."""

    level: Level = Level.sparse
    count: int = 50
    dir: Optional[str] = None
    scen: Optional[str] = None  # a MovingAI .scen file: its first ``count`` scenarios on its map
    cell_cm: float = 20.0  # scen: the map's cell
    benchmark: bool = False
    physics: int = 0
    max_time_s: Optional[float] = None

    def __post_init__(self):
        at_least("suite.count", self.count, 1)
        at_least("suite.physics", self.physics, 0)
        if self.max_time_s is not None:
            positive("suite.max_time_s", self.max_time_s)
        positive("suite.cell_cm", self.cell_cm)
        if self.dir and self.scen:
            raise ConfigError("suite.dir and suite.scen name two suites: give one")
        if (self.benchmark or LEVELS[self.level].suite_seed is None) and self.count > BENCHMARK_SIZE:
            # the other levels' suites are the held-out benchmark's first arenas (sim.suite_arenas)
            raise ConfigError(f"suite.count must be <= {BENCHMARK_SIZE} for level {self.level}, got {self.count}")


@dataclass
class ReportConf:
    out_dir: str = "outputs/report"
    sweep: Optional[str] = None  # build every table from this sweep id (default: each table's newest sweep)


@dataclass
class ExportConf:
    """``task=export_map``: the job's arena as a ROS map pair and an arena file naming it, into ``out``, with
    cells of ``cell_cm``."""

    out: Optional[str] = None
    cell_cm: float = 1.0

    def __post_init__(self):
        positive("export.cell_cm", self.cell_cm)


@dataclass
class Config:
    """The root of a job's config (see docs/pipeline.md for every key)."""

    task: Task = Task.run
    seed: int = 0
    sensors: Sensors = Sensors.groups
    sensing: Sensing = Sensing.cones  # how the kinematic backend senses (tuning included); PyBullet casts its rays
    tables: List[str] = field(default_factory=list)  # the report tables an experiment's sweep makes
    figures: bool = True  # a job's own trajectory and membership figures (the report draws what it shows)
    animation: Optional[bool] = None  # a GIF of the job's first episode (None: for a single job, not in sweeps)
    threads: Optional[int] = None  # threads for this job's compiled rollouts (default: numba's, every core)
    run_dir: Optional[str] = None  # task=sync: a job's output folder, whose results go to its store
    resume: Optional[str] = None  # with -m: the sweep (its id) to rerun, skipping the jobs that FINISHED in it
    checkpoints: str = "outputs/checkpoints"  # a tuning checkpoints in <this>/<its key>; the same command resumes
    controller: Any = MISSING  # these three built by pipeline.config.build
    env: EnvConf = MISSING
    sim: Any = MISSING
    optimiser: Any = MISSING
    tuning: TuningConf = MISSING
    episodes: EpisodesConf = MISSING
    tracking: TrackingConf = field(default_factory=TrackingConf)
    suite: SuiteConf = field(default_factory=SuiteConf)
    report: ReportConf = field(default_factory=ReportConf)
    export: ExportConf = field(default_factory=ExportConf)

    def __post_init__(self):
        at_least("seed", self.seed, 0)  # the held-out arenas' seeds are disjoint from non-negative job seeds'

    def sensor_model(self, noise_sd_cm: float = 0.0) -> SensorModel:
        """The sensor model ``sensors`` read the ``sensing`` way."""
        return sensor_model(str(self.sensors), sensing=str(self.sensing), noise_sd_cm=noise_sd_cm)

    def sensing_key(self) -> str:
        """The sensors as a tuning's cache key names them."""
        return f"{self.sensors}, {self.sensing}"


def _one_line(error: OmegaConfBaseException, where: str) -> str:
    message = str(error).splitlines()[0]
    key = getattr(error, "full_key", None)
    return f"{where}.{key}: {message}" if key else f"{where}: {message}"


def build(node, where: str):
    """The component a config node names by ``_target_``, made by ``hydra.utils.instantiate`` after its fields
    are typed against that class.

    Raises ConfigError for an unknown class, an unknown key, a value of the wrong type or one the class refuses.
    """
    data = OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else dict(node)
    target = data.pop("_target_", None)
    if target is None:
        raise ConfigError(f"{where} needs a _target_ naming its class")
    try:
        cls = get_class(target)
    except Exception as error:  # noqa: BLE001 - Hydra raises several kinds for a bad path
        raise ConfigError(f"{where}._target_: cannot import {target!r} ({str(error).splitlines()[0]})") from None
    try:
        typed = OmegaConf.merge(OmegaConf.structured(cls), data)
    except OmegaConfBaseException as error:
        raise ConfigError(_one_line(error, where)) from None
    with open_dict(typed):
        typed["_target_"] = target
    try:
        return instantiate(typed, _convert_="object", _recursive_=False)  # a nested _target_ is the component's
    except InstantiationException as error:  # the class refused a value: its own one-line error
        cause = error.__cause__
        raise (cause if isinstance(cause, ConfigError) else ConfigError(f"{where}: {cause or error}")) from None


def _check_known_keys(node, where: str) -> None:
    """Hydra's ``+key=value`` adds a key even to a typed node, and ``to_object`` then drops it: refuse it."""
    if not isinstance(node, DictConfig):
        return
    cls = OmegaConf.get_type(node)
    known = {"_target_", *(f.name for f in fields(cls))} if is_dataclass(cls) else None
    for key in node.keys():
        if known is not None and key not in known:
            raise ConfigError(f"{where}{key}: Key '{key}' not in '{cls.__name__}'")
        if OmegaConf.is_missing(node, key) or OmegaConf.is_interpolation(node, key):
            continue
        _check_known_keys(node[key], f"{where}{key}.")


def load(cfg: DictConfig) -> Config:
    """The composed config (the ``hydra`` node left out) as a :class:`Config` with built components."""
    plain = {k: v for k, v in cfg.items() if k != "hydra"}
    for key, node in plain.items():
        _check_known_keys(node, f"{key}.")
    components = {group: plain.pop(group) for group in COMPONENTS if group in plain}
    try:
        conf = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(Config), plain, dict.fromkeys(components)))
    except OmegaConfBaseException as error:
        raise ConfigError(_one_line(error, "config")) from None
    for group, node in components.items():
        setattr(conf, group, build(node, group))
    return conf
