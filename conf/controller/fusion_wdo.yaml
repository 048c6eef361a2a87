# The fusion navigator tuned by the optimiser group's tuner (WDO by default) through the rollout fitness on
# training_per_level arenas of every benchmark level plus the paper's two; the winner of its seeds picked on
# validation_per_level arenas of every level.  Reuses the newest finished tuning with the same key.
defaults:
  - /schema/controller@_here_: FusionController
  - _self_
name: fusion_wdo
label: Fusion-WDO
colour: purple
params: tuned
