# The goal tracker alone: turns toward the goal (in place when it lies behind) and drives at it,
# blind to obstacles.  The floor of every comparison; its wheels run backwards too.
defaults:
  - /schema/controller@_here_: Baseline
  - _self_
name: straight
label: Straight to the goal
colour: grey
drives: sim.policies.StraightPolicy
settings:  # its class's arguments (the rest keep the class's defaults)
  gain_per_rad: 2.0
