"""Entry point: ``python -m pipeline [overrides]`` (Hydra 1.3; see docs/pipeline.md)."""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig

from .config import register

register()


@hydra.main(config_path="../conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig):
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    from .config import load
    from .errors import ConfigError, TrackingError
    from .jobs import JobContext, run_job

    hydra_cfg = HydraConfig.get()
    multirun = hydra_cfg.mode == RunMode.MULTIRUN
    conf_dirs = tuple(Path(s.path) for s in hydra_cfg.runtime.config_sources if s.schema == "file")
    context = JobContext(
        sweep_dir=Path(hydra_cfg.sweep.dir) if multirun else None,
        job_num=hydra_cfg.job.num if multirun else None,
        experiment=hydra_cfg.runtime.choices.get("experiment"),
        conf_dirs=conf_dirs,
        output_dir=Path(hydra_cfg.runtime.output_dir),
        overrides=tuple(hydra_cfg.overrides.task),
    )
    try:
        return run_job(load(cfg), context)
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(2)
    except TrackingError as error:
        print(f"error: {error}", file=sys.stderr)
        sys.exit(3)


if __name__ == "__main__":
    main()
