# A local artificial potential field on the 14 range readings (the goal pulls, near readings push),
# with oscillation detection: a stall starts a spell of boundary following.  Turns in place.
defaults:
  - /schema/controller@_here_: Baseline
  - _self_
name: apf
label: Potential field
colour: purple
drives: sim.policies.ApfPolicy
settings:  # its class's arguments (the rest keep the class's defaults)
  k_rep: 0.3
  influence_cm: 30.0
  window_s: 3.0
  stall_cm: 8.0
  escape_s: 4.0
