"""Every config option composes and builds, bad settings fail in-process with one line, and a job's run ends
FAILED or KILLED when it must."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import ConfigCompositionException
from omegaconf import OmegaConf
from servers import empty_store

from hydra_plugins.covering_sweeper import covering_jobs
from pipeline import controllers, optimisers, simulators
from pipeline.config import build, load
from pipeline.controllers import SHIPPED_DIR, FusionController
from pipeline.errors import ConfigError
from pipeline.schemas import register
from sim.policies.fusion import CRISP

CONF = Path(__file__).parents[1] / "conf"
register()


def options(group: str) -> list[str]:
    """A group's options; files starting with ``_`` are parts the options share."""
    return sorted(p.stem for p in (CONF / group).glob("*.yaml") if not p.stem.startswith("_"))


def composed(*overrides, hydra_config=False):
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3", job_name="pipeline"):
        return compose("config", overrides=list(overrides), return_hydra_config=hydra_config)


KINDS = {"controller": controllers.Controller, "sim": simulators.Kinematic, "optimiser": optimisers.Optimiser}


@pytest.mark.parametrize("group", ["controller", "env", "sim", "optimiser", "tuning", "episodes"])
def test_every_option_of_every_group_composes_and_builds(group):
    assert options(group)
    for name in options(group):
        conf = load(composed(f"{group}={name}"))
        node = getattr(conf, group)
        if isinstance(node, (optimisers.Pygmo, optimisers.NiaPy)):  # a library's tuner is named by its algorithm
            assert name in ("pygmo", "niapy") or conf.optimiser.label.lower() == name
        elif group in ("controller", "env", "optimiser"):
            assert node.name == name
        if group in KINDS:
            assert isinstance(node, KINDS[group])


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["+controller.gain=2"], "controller.gain: Key 'gain' not in 'FuzzyController'"),
        (["controller.gain_per_rad=abc"], "controller.gain_per_rad"),
        (["controller.defuzz=centre"], "expected one of [weighted_average, centroid]"),
        (["controller=t1sfls", "controller.params_from=abc"], "controller.params_from is for tuned parameters"),
        (["+optimiser.RT=2", "optimiser=pso"], "optimiser.RT: Key 'RT' not in 'PSO'"),
        (["optimiser.alpha=-1"], "optimiser.alpha must be >= 0"),
        (
            ["tuning.bounds.input_low=[65,1,20]", "tuning.bounds.input_high=[30,3.5,150]"],
            "input a bounds must be finite",
        ),
        (["tuning.bounds.output_low=[0,1,6.7]"], "tuning.bounds: output a bounds must stay > 0"),
        (["tuning.bounds.input_low=[30,1]"], "tuning.bounds.input_low must be [a, b, c]"),
        (["tuning.pop_size=1"], "tuning.pop_size must be >= 2"),
        (["tuning.seeds=[]"], "tuning.seeds must list at least one seed"),
        (["sim.dt_s=0"], "sim.dt_s must be > 0"),
        (["sim.dt_s=0.013"], "whole number of physics steps"),
        (["sim.profile=wobbly"], "expected one of [ideal, khepera_real, noise_2cm, noise_5cm, noise_10cm]"),
        (["sensors=sonar"], "expected one of [groups, narrow, paper_literal]"),
        (["sensing=sonar"], "expected one of [cones, rays]"),
        (["episodes.count=0"], "episodes.count must be >= 1"),
        (["seed=-1"], "seed must be >= 0"),
        (["suite.level=hard"], "suite.level"),
        (["suite.level=trap", "suite.count=201"], "suite.count must be <= 200 for level trap"),
        (["suite.benchmark=true", "suite.count=201"], "suite.count must be <= 200 for level sparse"),
        (["suite.physics=-1"], "suite.physics must be >= 0"),
        (["suite.max_time_s=0"], "suite.max_time_s must be > 0"),
        (["suite.max_time_s=nan"], "suite.max_time_s must be > 0"),
        (["episodes.held_out=201"], "episodes.held_out must be <= 200"),
        (["episodes.held_out=-2"], "episodes.held_out must be >= 0"),
        (["animation=maybe"], "animation"),
        (
            ["controller=bug2", "controller.settings.lost_cm=5"],
            "controller 'bug2' (sim.policies.Bug2Policy): lost_cm must exceed want_cm",
        ),
        (
            ["controller=tangentbug", "controller.settings.look_cm=0"],
            "tangentbug' (sim.policies.TangentBugPolicy): look_cm must be > 0",
        ),
        (["controller=dwa", "controller.settings.progress=-1"], "progress must be a finite weight >= 0"),
        (["controller=dwa", "+controller.settings.every=0"], "every must be > 0"),
        (["controller=apf", "controller.settings.k_rep=nan"], "k_rep must be > 0 and finite"),
        (["controller=apf", "+controller.settings.bogus=1"], "unexpected keyword argument 'bogus'"),
        (["controller=apf", "controller.drives=sim.policies.Nothing"], "(sim.policies.Nothing): Error locating target"),
        (["controller=fusion", "controller.params=published"], "the fusion navigator has initial, tuned or shipped"),
        (["controller=t1sfls", "controller.params=shipped"], "controller.params=shipped is the fusion navigator's"),
        (["controller=fusion_wdo", "controller.shipped=nowhere.yaml"], "controller.shipped=nowhere.yaml: no such file"),
        (["controller=fusion_wdo", "controller.tune_on=job_arena"], "tunes on training levels"),
        (["controller=fusion_wdo", "controller.decide_every=0"], "controller.decide_every=0: a whole number of steps"),
        (["controller=fusion_wdo", "controller.decide_every=1.5"], "decide_every"),
        (["tuning.fusion.training_per_level=-1"], "tuning.fusion.training_per_level must be >= 0"),
        (["controller=mlp_wdo", "controller.hidden=0"], "controller.hidden must be >= 1"),
        (["controller=mlp_wdo", "controller.params=published"], "the MLP has initial or tuned parameters"),
        (["controller=gym_policy", "~controller.acts._target_"], "acts needs a _target_ naming a callable"),
        (
            ["controller=gym_policy", "controller.acts._target_=sim.gym.ENV_ID"],
            "acts._target_=sim.gym.ENV_ID: not callable",
        ),
        (["tuning.fusion.collision_penalty=0"], "tuning.fusion.collision_penalty must be > 0"),
        (["+tuning.collision_penalty=nan"], "tuning.collision_penalty must be > 0 and finite"),
    ],
)
def test_bad_settings_fail_naming_them(overrides, message):
    """Types and choices fail as Hydra composes (its message names the key); the rest as one ConfigError line."""
    try:
        load(composed(*overrides))
    except ConfigError as error:
        assert message in str(error) and "\n" not in str(error)
    except ConfigCompositionException as error:
        chain = f"{error} {error.__cause__}"
        assert message in chain
    else:
        pytest.fail(f"{overrides} was accepted")


def test_a_class_outside_the_pipeline_is_built_by_target_with_typed_fields():
    node = {"_target_": "pipeline.simulators.Kinematic", "dt_s": "0.2"}
    assert build(node, "sim") == simulators.Kinematic(dt_s=0.2)
    with pytest.raises(ConfigError, match="sim.dt: Key 'dt' not in 'Kinematic'"):
        build({"_target_": "pipeline.simulators.Kinematic", "dt": 0.2}, "sim")
    with pytest.raises(ConfigError, match="sim._target_: cannot import 'pipeline.nowhere.Thing'"):
        build({"_target_": "pipeline.nowhere.Thing"}, "sim")


def test_every_experiment_composes_as_a_multirun():
    assert options("experiment")
    for name in options("experiment"):
        cfg = composed(f"experiment={name}", hydra_config=True)
        assert str(cfg.hydra.mode).endswith("MULTIRUN"), name
        assert cfg.hydra.sweeper.params, name
        assert cfg.hydra.launcher._target_.endswith("JoblibLauncher") and cfg.threads == 1, name  # every core


def test_the_sweeper_checks_one_job_per_new_value_before_launch():
    grid = [[f"env={e}", f"controller={c}", f"sim={s}"] for e in "ab" for c in "xyz" for s in "kp"]
    checked = covering_jobs(grid)
    assert len(checked) == 5  # (a, x, k), then the first job with p, with y, with z and with b
    assert {o for job in checked for o in job} == {o for job in grid for o in job}
    assert covering_jobs([["env=a"], ["env=a"]]) == [["env=a"]]
    assert composed(hydra_config=True).hydra.sweeper._target_ == "hydra_plugins.covering_sweeper.CoveringSweeper"


def test_a_sweep_on_the_command_line_replaces_the_experiments_sweep_of_that_key():
    from pipeline.callbacks import sweep_size

    def size(overrides: list[str]) -> int:
        hydra = {"overrides": {"task": overrides}, "sweeper": {"params": {"controller": "a,b,c", "suite.level": "x,y"}}}
        return sweep_size(OmegaConf.create({"hydra": hydra}))

    assert size([]) == 6
    assert size(["suite.level=x,y,z"]) == 9  # the experiment's two levels replaced, not multiplied
    assert size(["controller=a", "seed=0,1"]) == 4


@pytest.mark.parametrize("launcher", ["basic", "joblib", "slurm", "ray"])
def test_every_launcher_preset_composes(launcher):
    cfg = composed(f"hydra/launcher={launcher}", hydra_config=True)
    assert cfg.hydra.launcher._target_.split(".")[-1] in (
        "BasicLauncher",
        "JoblibLauncher",
        "SlurmLauncher",
        "RayLauncher",
    )


def test_the_job_name_and_defaults():
    cfg = composed(hydra_config=True)
    assert cfg.hydra.job.name == "pipeline"
    conf = load(cfg)
    assert (conf.controller.name, conf.env.name, conf.sim.backend, conf.optimiser.name) == (
        "fwdo",
        "walls",
        "pybullet",
        "wdo",
    )
    assert conf.controller.tuned and conf.episodes.count == 1 and conf.tuning.pop_size == 10
    assert conf.sensor_model().sensing == "cones" and conf.sensing_key() == "groups, cones"
    rays = load(composed("sensing=rays"))
    assert rays.sensor_model().sensing == "rays" and rays.sensing_key() != conf.sensing_key()


def test_the_fusion_navigator_drives_with_its_guard_and_tunes_without_it():
    guarded = load(composed("controller=fusion_wdo")).controller
    unguarded = load(composed("controller=fusion_wdo", "controller.guard=false")).controller
    assert guarded.policy(None).params.guard and not unguarded.policy(None).params.guard
    theta = guarded.search_space(None)[0][None]
    assert not guarded.population(theta).params.guard  # the tuner scores the navigator's own commands
    assert guarded.tuning_settings() == unguarded.tuning_settings()  # one tuning serves both
    no_map = load(composed("controller=fusion_wdo", "controller.mapping=false")).controller
    assert not no_map.policy(None).params.mapping and no_map.tuning_settings() != guarded.tuning_settings()
    slower = load(composed("controller=fusion_wdo", "controller.decide_every=3")).controller
    assert slower.policy(None).params.decide_every == 3 and slower.population(theta).params.decide_every == 3
    assert guarded.policy(None).params.decide_every == 1 and slower.tuning_settings() != guarded.tuning_settings()


def test_fusion_wdo_drives_the_shipped_values_and_fusion_wdo_tune_tunes_them_afresh(tmp_path, monkeypatch):
    shipped = load(composed("controller=fusion_wdo")).controller
    values = FusionController.theta_from_file(SHIPPED_DIR / "fusion_wdo.yaml")
    assert not shipped.tuned and np.array_equal(shipped.preset(), values)
    assert np.array_equal(shipped.policy(None).params.crisp[0], values[-len(CRISP) :])
    afresh = load(composed("controller=fusion_wdo_tune")).controller
    assert afresh.tuned and afresh.preset() is None and afresh.tuning_settings() == shipped.tuning_settings()
    (tmp_path / "bad.yaml").write_text("look_cm: 60\n")
    monkeypatch.setattr(controllers, "SHIPPED_DIR", tmp_path)
    with pytest.raises(ConfigError, match=r"^presets/bad.yaml: not the fusion navigator's parameters \(missing"):
        FusionController(name="f", label="F", params="shipped", shipped="bad.yaml").preset()


def job_config(tmp_path, *overrides):
    store = empty_store(f"sqlite:///{tmp_path / 'mlflow.db'}")
    return load(composed(*overrides, f"tracking.uri={store}"))


@pytest.mark.parametrize("error, status", [(RuntimeError("boom"), "FAILED"), (KeyboardInterrupt(), "KILLED")])
@pytest.mark.slow
def test_a_job_that_fails_or_is_interrupted_ends_its_run_so(tmp_path, monkeypatch, error, status):
    from mlflow.tracking import MlflowClient

    from pipeline import jobs

    def broken(*args, **kwargs):
        raise error

    monkeypatch.setattr(controllers.FuzzyController, "policy", broken)
    with pytest.raises(type(error)):
        jobs.run_job(job_config(tmp_path, "controller=t1sfls", "sim=kinematic"))
    client = MlflowClient(f"sqlite:///{tmp_path / 'mlflow.db'}")
    (run,) = client.search_runs([client.get_experiment_by_name("fuzzy-wdo").experiment_id])
    assert run.info.status == status
    assert ("boom" in run.data.tags["error"]) if status == "FAILED" else "interrupted" in run.data.tags["error"]


@pytest.mark.slow
def test_figures_off_logs_the_episodes_without_the_jobs_own_figures(tmp_path):
    from mlflow.tracking import MlflowClient

    from pipeline import jobs

    summary = jobs.run_job(job_config(tmp_path, "controller=t1sfls", "sim=kinematic", "figures=false", "threads=1"))
    assert summary["reached"] == 1.0
    client = MlflowClient(f"sqlite:///{tmp_path / 'mlflow.db'}")
    (run,) = client.search_runs([client.get_experiment_by_name("fuzzy-wdo").experiment_id])
    artifacts = {a.path for a in client.list_artifacts(run.info.run_id)}
    assert "episodes.csv" in artifacts and "theta.yaml" not in artifacts and "trajectory.png" not in artifacts


@pytest.mark.slow
def test_the_in_arena_protocol_tunes_on_the_job_arena_alone(tmp_path):
    """fwdo_arena (the paper's protocol) tunes on the arena it drives, from its jittered starts; fwdo on the
    training arenas: different tunings, never reused for each other."""
    from mlflow.tracking import MlflowClient

    from pipeline import jobs

    tiny = ["task=tune", "env=obstacles", "sim=kinematic", "threads=1", "tuning=tables", "tuning.pop_size=4"]
    tiny += ["tuning.max_iter=1", "tuning.seeds=[0]", "tuning.training.sparse=1", "tuning.training.dense=0"]
    tiny += ["tuning.training.validation_sparse=1", "tuning.training.validation_dense=0"]
    for controller in ("fwdo_arena", "fwdo"):
        jobs.run_job(job_config(tmp_path, f"controller={controller}", *tiny))
    client = MlflowClient(f"sqlite:///{tmp_path / 'mlflow.db'}")
    runs = {
        r.data.tags["controller"]: r
        for r in client.search_runs([client.get_experiment_by_name("fuzzy-wdo").experiment_id])
    }
    in_arena, held_out = runs["fwdo_arena"].data, runs["fwdo"].data
    starts = load(composed("tuning=tables")).tuning.training.starts_per_arena
    assert in_arena.metrics["tune_training_pairs"] == starts  # one arena
    assert held_out.metrics["tune_training_pairs"] > starts
    assert in_arena.tags["tune_key"] != held_out.tags["tune_key"]
    assert "tune_seed0_validation_cost" in held_out.metrics
    assert "tune_seed0_validation_cost" not in in_arena.metrics  # no held-out validation under this protocol


@pytest.mark.slow
def test_under_its_own_protocol_the_papers_claim_holds_fuzzy_wdo_ends_shorter_than_t1sfls(tmp_path):
    """Tuned on the very arena it drives (quick budget), Fuzzy-WDO reaches the goal of the paper's obstacles
    and walls arenas by a shorter path than the untuned T1-SFLS; docs/results.md has the tables budget."""
    from pipeline import jobs

    for env in ("obstacles", "walls"):
        length = {}
        for controller in ("t1sfls", "fwdo_arena"):
            conf = job_config(tmp_path, f"controller={controller}", f"env={env}", "sim=kinematic", "animation=false")
            summary = jobs.run_job(conf)
            assert summary["reached"] == 1, (env, controller)
            length[controller] = summary["path_length_cm"]
        assert length["fwdo_arena"] < length["t1sfls"], (env, length)


@pytest.mark.slow
def test_a_suite_of_the_users_own_arena_files(tmp_path):
    """suite.dir=FOLDER drives every arena file in it; a bad file is one line of config error, before any run."""
    import shutil

    from mlflow.tracking import MlflowClient

    from pipeline import jobs

    folder = tmp_path / "mine"
    folder.mkdir()
    for name in ("walls", "obstacles"):
        shutil.copy(CONF / "env" / f"{name}.yaml", folder / f"{name}.yaml")
    summary = jobs.run_job(job_config(tmp_path, "task=suite", f"suite.dir={folder}", "controller=t1sfls", "threads=1"))
    assert summary["arenas"] == 2
    client = MlflowClient(f"sqlite:///{tmp_path / 'mlflow.db'}")
    (run,) = client.search_runs([client.get_experiment_by_name("fuzzy-wdo").experiment_id])
    table = __import__("pandas").read_csv(client.download_artifacts(run.info.run_id, "suite.csv", str(tmp_path)))
    assert sorted(table["arena"]) == ["obstacles", "walls"] and run.data.tags["suite_level"] == "dir"
    (folder / "broken.yaml").write_text("name: broken\narena: {width: 100}\n")
    with pytest.raises(ConfigError, match="broken") as error:
        jobs.run_job(job_config(tmp_path, "task=suite", f"suite.dir={folder}", "controller=t1sfls"))
    assert "\n" not in str(error.value)
    assert len(client.search_runs([client.get_experiment_by_name("fuzzy-wdo").experiment_id])) == 1  # no new run
    (tmp_path / "empty").mkdir()
    with pytest.raises(ConfigError, match="no arena files"):
        jobs.run_job(job_config(tmp_path, "task=suite", f"suite.dir={tmp_path / 'empty'}"))
    with pytest.raises(ConfigError, match="no such folder"):
        jobs.run_job(job_config(tmp_path, "task=suite", f"suite.dir={tmp_path / 'missing'}"))


@pytest.mark.slow
def test_suite_max_time_caps_every_episode(tmp_path):
    """suite.max_time_s shortens each arena's own limit: no episode runs past it."""
    from mlflow.tracking import MlflowClient

    from pipeline import jobs

    capped = ["task=suite", "suite.level=sparse", "suite.count=3", "suite.max_time_s=2", "controller=t1sfls"]
    summary = jobs.run_job(job_config(tmp_path, *capped, "threads=1"))
    client = MlflowClient(f"sqlite:///{tmp_path / 'mlflow.db'}")
    (run,) = client.search_runs([client.get_experiment_by_name("fuzzy-wdo").experiment_id])
    table = __import__("pandas").read_csv(client.download_artifacts(run.info.run_id, "suite.csv", str(tmp_path)))
    assert len(table) == 3 and (table["time_s"] <= 2.0).all() and summary["reached_rate"] == 0.0


def test_the_readme_counts_the_benchmark_its_experiment_file_sweeps():
    import yaml

    root = Path(__file__).parents[1]
    params = yaml.safe_load((root / "conf" / "experiment" / "benchmark.yaml").read_text())["hydra"]["sweeper"]["params"]
    controllers, levels = (len(str(params[key]).split(",")) for key in ("controller", "suite.level"))
    assert f"the leaderboard: {controllers} controllers x {levels} levels" in (root / "README.md").read_text()
