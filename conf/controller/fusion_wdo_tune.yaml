# The fusion navigator tuned here by the optimiser group's tuner (WDO by default) through the rollout fitness
# on training_per_level arenas of every benchmark level plus the paper's two; the winner of its seeds picked
# on validation_per_level arenas of every level.  Reuses the newest finished tuning with the same key.
defaults:
  - fusion_wdo
  - _self_
name: fusion_wdo_tune
label: Fusion-WDO (tuned here)
params: tuned
