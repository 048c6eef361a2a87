# PyBullet physics with the khepera_real profile (wheel mismatch, axle error, motor lag,
# ultrasonic noise and dropouts, drawn from the job's seed): the stand-in for the real robot.
defaults:
  - /schema/sim@_here_: PyBullet
  - _self_
profile: khepera_real
