# The dynamic window approach on the 14 range readings: score the wheel speeds reachable in one step
# (heading, progress, clearance from remembered echoes, speed), with a stuck recovery.  Turns in place.
defaults:
  - /schema/controller@_here_: DwaController
  - _self_
name: dwa
label: Dynamic window
colour: teal
