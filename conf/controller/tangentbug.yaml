# TangentBug on the 14 range readings: head for the free point of least heuristic distance to the goal,
# follow the boundary out of local minima, leave it when the goal's free corridor ends nearer than
# anything seen while following; back where following began it gives up.  Turns in place.
defaults:
  - /schema/controller@_here_: Baseline
  - _self_
name: tangentbug
label: TangentBug
colour: olive
drives: sim.policies.TangentBugPolicy
settings:  # its class's arguments (the rest keep the class's defaults)
  look_cm: 60.0
  want_cm: 7.0
  lost_cm: 17.0
  leave_margin_cm: 10.0
