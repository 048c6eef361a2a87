# Bug2 on the 14 range readings: drive the start-goal line, follow the boundary around what blocks it,
# leave it on the line nearer the goal; back at the hit point it gives up.  Turns in place.
defaults:
  - /schema/controller@_here_: Baseline
  - _self_
name: bug2
label: Bug2
colour: brown
drives: sim.policies.Bug2Policy
settings:  # its class's arguments (the rest keep the class's defaults)
  hit_cm: 10.0
  want_cm: 7.0
  lost_cm: 17.0
  leave_margin_cm: 5.0
