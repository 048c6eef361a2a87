# Exact differential-drive kinematics (the backend tuning always uses).
defaults:
  - /schema/sim@_here_: Kinematic
  - _self_
profile: ideal
