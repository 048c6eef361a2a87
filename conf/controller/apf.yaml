# A local artificial potential field on the 14 range readings (the goal pulls, near readings push),
# with oscillation detection: a stall starts a spell of boundary following.  Turns in place.
defaults:
  - /schema/controller@_here_: ApfController
  - _self_
name: apf
label: Potential field
colour: purple
