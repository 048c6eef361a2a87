# TangentBug on the 14 range readings: head for the free point of least heuristic distance to the goal,
# follow the boundary out of local minima, leave it when the goal's free corridor ends nearer than
# anything seen while following; back where following began it gives up.  Turns in place.
defaults:
  - /schema/controller@_here_: TangentBugController
  - _self_
name: tangentbug
label: TangentBug
colour: olive
