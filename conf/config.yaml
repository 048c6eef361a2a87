# The pipeline's root config: `python -m pipeline env=walls controller=fwdo`.
# Groups: controller, env (every arena file in conf/env), sim, optimiser, experiment,
# hydra/launcher.  Every key is typed by pipeline/schema.py.
defaults:
  - schema
  - controller: fwdo
  - env: walls
  - sim: pybullet
  - optimiser: wdo
  - _self_
  - optional experiment: null
  - override hydra/launcher: basic
  - override hydra/job_logging: none
  - override hydra/hydra_logging: none

task: run
seed: 0
sensors: groups

hydra:
  job:
    name: pipeline
    chdir: false
  run:
    dir: outputs/hydra/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: outputs/hydra/multirun/${now:%Y-%m-%d_%H-%M-%S}
  callbacks:
    mlflow_parent:
      _target_: pipeline.callbacks.ParentRun
