# The fusion navigator with the values set by hand: goal seeking, avoidance and boundary following fused
# by a fuzzy system's weights, a memory per robot (mode, side, goal distance while following, watches for
# loops), the full wheel range (turning in place).  docs/fusion.md.
defaults:
  - /schema/controller@_here_: FusionController
  - _self_
name: fusion
label: Fusion (hand-set)
colour: teal
params: initial
