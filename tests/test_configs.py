"""Every config option composes against the schemas, and a job's run ends FAILED or KILLED when it must."""

from __future__ import annotations

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf

from pipeline.schema import register
from pipeline.tuning import TUNERS

CONF = Path(__file__).parents[1] / "conf"
register()


def options(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


def composed(*overrides, hydra_config=False):
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3", job_name="pipeline"):
        return compose("config", overrides=list(overrides), return_hydra_config=hydra_config)


@pytest.mark.parametrize("group", ["controller", "env", "sim", "optimiser"])
def test_every_option_of_every_group_composes(group):
    assert options(group)
    for name in options(group):
        cfg = composed(f"{group}={name}")
        node = cfg[group]
        if group in ("controller", "env"):
            assert node.name == name
        if group == "optimiser":
            assert node.name in TUNERS and name.startswith(node.name)
        OmegaConf.to_container(cfg, resolve=True, throw_on_missing=True)


def test_every_experiment_composes_as_a_multirun():
    assert options("experiment")
    for name in options("experiment"):
        cfg = composed(f"experiment={name}", hydra_config=True)
        assert str(cfg.hydra.mode).endswith("MULTIRUN"), name
        assert cfg.hydra.sweeper.params, name


@pytest.mark.parametrize("launcher", ["basic", "joblib", "slurm", "ray"])
def test_every_launcher_preset_composes(launcher):
    cfg = composed(f"hydra/launcher={launcher}", hydra_config=True)
    assert cfg.hydra.launcher._target_.split(".")[-1] in (
        "BasicLauncher", "JoblibLauncher", "SlurmLauncher", "RayLauncher")


def test_the_job_name_and_defaults():
    cfg = composed(hydra_config=True)
    assert cfg.hydra.job.name == "pipeline"
    assert (cfg.controller.name, cfg.env.name, cfg.sim.backend, cfg.optimiser.name) == (
        "fwdo", "walls", "pybullet", "wdo")


def job_config(tmp_path, *overrides):
    cfg = composed(*overrides, f"tracking.uri=sqlite:///{tmp_path / 'mlflow.db'}")
    return OmegaConf.to_container(cfg, resolve=True)


@pytest.mark.parametrize("error, status", [(RuntimeError("boom"), "FAILED"), (KeyboardInterrupt(), "KILLED")])
def test_a_job_that_fails_or_is_interrupted_ends_its_run_so(tmp_path, monkeypatch, error, status):
    from mlflow.tracking import MlflowClient

    from pipeline import controllers, jobs

    def broken(*args, **kwargs):
        raise error

    monkeypatch.setattr(controllers, "policy", broken)
    with pytest.raises(type(error)):
        jobs.run_job(job_config(tmp_path, "controller=t1sfls", "sim=kinematic"))
    client = MlflowClient(f"sqlite:///{tmp_path / 'mlflow.db'}")
    (run,) = client.search_runs([client.get_experiment_by_name("fuzzy-wdo").experiment_id])
    assert run.info.status == status
    assert ("boom" in run.data.tags["error"]) if status == "FAILED" else "interrupted" in run.data.tags["error"]
