# The dynamic window approach on the 14 range readings: score the wheel speeds reachable in one step
# (heading, progress, clearance from remembered echoes, speed), with a stuck recovery.  Turns in place.
defaults:
  - /schema/controller@_here_: Baseline
  - _self_
name: dwa
label: Dynamic window
colour: teal
drives: sim.policies.DwaPolicy
settings:  # its class's arguments (the rest keep the class's defaults)
  accel_cm_s2: 40.0
  horizon_s: 2.0
  heading: 0.5
  progress: 1.5
  clearance: 0.6
  velocity: 0.4
