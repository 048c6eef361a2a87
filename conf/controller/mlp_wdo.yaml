# The learned baseline: a perceptron of 8 tanh units (178 parameters) on the fusion navigator's
# observations, with no memory and no map, tuned here by the optimiser group's tuner (WDO by default)
# through the same rollout fitness, training levels, validation pools and budget as the fusion
# navigator (tuning.fusion).  Reuses the newest finished tuning with the same key.
defaults:
  - /schema/controller@_here_: MLPController
  - _self_
name: mlp_wdo
label: MLP-WDO  # the label gets the parameter count: MLP-WDO (178 parameters)
colour: olive
params: tuned
hidden: 8
