"""Entry point: ``python -m pipeline [overrides]`` (Hydra 1.3; see docs/pipeline.md)."""

from __future__ import annotations

import contextlib
import os
import sys

import hydra
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from . import tracking, warmup
from .schema import register

register()


def cli(argv: list[str]) -> bool:
    """Hydra's main, with two helpers started before Hydra composes the config: one imports MLflow and
    serves the job's MLflow calls (pipeline.tracking.StoreHelper), one compiles the kernels (pipeline.warmup).

    Returns whether it ran as a single job (no launcher processes to shut down).
    """
    modes = set()
    store = tracking.store_helper(warmup.wanted(argv))  # forked first: nothing else is loaded or running yet
    with store or contextlib.nullcontext(), warmup.helper(argv) as warm:

        @hydra.main(config_path="../conf", config_name="config", version_base="1.3")
        def main(cfg: DictConfig):
            from hydra.core.hydra_config import HydraConfig

            from .errors import ConfigError
            from .jobs import run_job

            hydra_cfg = HydraConfig.get()
            multirun = hydra_cfg.mode == RunMode.MULTIRUN
            modes.add(hydra_cfg.mode)
            settings = OmegaConf.to_container(cfg, resolve=True)
            try:
                return run_job(settings, sweep_dir=hydra_cfg.sweep.dir if multirun else None,
                               job_num=hydra_cfg.job.num if multirun else None, warm=warm, store=store)
            except ConfigError as error:
                print(f"error: {error}", file=sys.stderr)
                sys.exit(2)

        main()
    return modes == {RunMode.RUN}


if __name__ == "__main__":
    if cli(sys.argv[1:]):
        # The job's files are written and its run ended: skip the interpreter's teardown of MLflow,
        # SQLAlchemy and numba (about a second), as a command-line tool may.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(0)
