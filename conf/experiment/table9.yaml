# @package _global_
# Table 9 (Figs 18, 19): the 'real robot' runs, here PyBullet with the khepera_real profile.
defaults:
  - override /optimiser: wdo_tables
  - override /sim: pybullet_real
table: table9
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
