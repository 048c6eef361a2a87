# A Gymnasium-side policy in the pipeline (docs/gym.md): acts._target_ names any importable callable
# that maps the env's observations of N robots to wheel speeds (N, 2) cm/s; the other keys of acts
# are its keyword arguments.  This one steers at the goal and sees nothing.
defaults:
  - /schema/controller@_here_: GymController
  - _self_
name: gym_policy
label: Gymnasium policy (toward the goal)
colour: teal
acts:
  _target_: sim.gym.toward_goal
  gain_per_rad: 8.0
