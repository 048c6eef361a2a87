# @package _global_
# Table 7 (Figs 11-14): Fuzzy-WDO against our re-implementation of reference [23].
defaults:
  - override /optimiser: wdo_tables
  - override /sim: kinematic
table: table7
episodes:
  count: 5
  jitter_cm: 5.0
  jitter_deg: 10.0
  noise_sd_cm: 1.0
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      env: ref23_empty,ref23_four
      controller: faisal2013,fwdo
