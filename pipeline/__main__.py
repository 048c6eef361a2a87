"""Entry point: ``python -m pipeline [overrides]`` (Hydra 1.3; see docs/pipeline.md)."""

from __future__ import annotations

import sys

import hydra
from omegaconf import DictConfig, OmegaConf

from .schema import register

register()
_HELPER = None  # the MLflow helper process of this invocation, started below before Hydra composes


@hydra.main(config_path="../conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig):
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    from .errors import ConfigError
    from .jobs import run_job

    hydra_cfg = HydraConfig.get()
    multirun = hydra_cfg.mode == RunMode.MULTIRUN
    settings = OmegaConf.to_container(cfg, resolve=True)
    try:
        return run_job(settings, sweep_dir=hydra_cfg.sweep.dir if multirun else None,
                       job_num=hydra_cfg.job.num if multirun else None, helper=_HELPER)
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    wants_help = any(a in ("--help", "-h", "--hydra-help", "--cfg", "-c", "--info", "--shell-completion")
                     or a.startswith("--cfg") for a in sys.argv[1:])
    if not wants_help:
        from .tracking import MlflowHelper

        _HELPER = MlflowHelper()
    try:
        main()
    finally:
        if _HELPER is not None:
            _HELPER.close()
