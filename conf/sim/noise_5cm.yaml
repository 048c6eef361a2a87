# The kinematic backend with the ideal robot's ultrasonic ranges under 5 cm of Gaussian noise (no
# dropout): a sensor-noise level of experiment=type2.
defaults:
  - /schema/sim@_here_: Kinematic
  - _self_
profile: noise_5cm
