# PyBullet physics, the nominal robot: 360 Hz physics under the 10 Hz control step.
defaults:
  - /schema/sim@_here_: PyBullet
  - _self_
profile: ideal
