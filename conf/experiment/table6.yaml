# @package _global_
# Table 6 (Figs 8, 9): T1-SFLS against Fuzzy-WDO in simulation, path length and time.
# Each cell: 5 episodes (jittered starts, 1 cm sensor noise), mean and spread.
defaults:
  - override /optimiser: wdo_tables
  - override /sim: kinematic
table: table6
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
