"""Entry point: ``python -m pipeline [overrides]`` (Hydra 1.3; see docs/pipeline.md)."""

from __future__ import annotations

import sys

import hydra
from omegaconf import DictConfig, OmegaConf

from .schema import register

register()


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
                       job_num=hydra_cfg.job.num if multirun else None)
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
