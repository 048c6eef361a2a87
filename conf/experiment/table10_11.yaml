# @package _global_
# Tables 10-11: simulation against experiment on the same arenas: kinematic ideal
# against PyBullet khepera_real, path length (10) and time (11), per controller.
defaults:
  - override /optimiser: wdo_tables
table: table10_11
episodes:
  count: 5
  jitter_cm: 5.0
  jitter_deg: 10.0
  noise_sd_cm: 1.0
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      env: obstacles,walls
      controller: t1sfls,fwdo
      sim: kinematic,pybullet_real
