# Bug2 on the 14 range readings: drive the start-goal line, follow the boundary around what blocks it,
# leave it on the line nearer the goal; back at the hit point it gives up.  Turns in place.
defaults:
  - /schema/controller@_here_: Bug2Controller
  - _self_
name: bug2
label: Bug2
colour: brown
