# The pipeline's root config: `python -m pipeline env=walls controller=fwdo`.
# Groups, one concern each: controller, env (every arena file in conf/env), sim (the backend),
# optimiser (the tuner), tuning (its budget, fitness and training arenas), episodes,
# experiment (a sweep that makes report tables), hydra/launcher.  Root keys are typed by
# pipeline/config.py; the controller, sim and optimiser options by the class their _target_ names.
defaults:
  - schema
  - controller: fwdo
  - env: walls
  - sim: pybullet
  - optimiser: wdo
  - tuning: quick
  - episodes: single
  - _self_
  - optional experiment: null
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none
  - override hydra/help: menu

hydra:
  job:
    name: pipeline
    chdir: false
  run:
    dir: outputs/hydra/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: outputs/hydra/multirun/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:  # Hydra's basic sweeper, checking one job per value before launch instead of every job
    _target_: hydra_plugins.covering_sweeper.CoveringSweeper
  callbacks:
    places:
      _target_: pipeline.callbacks.Places
    mlflow_parent:
      _target_: pipeline.callbacks.ParentRun
