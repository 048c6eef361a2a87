# @package _global_
# Table 8 (Figs 15-16): Fuzzy-WDO against our re-implementation of reference [24].
defaults:
  - override /optimiser: wdo_tables
  - override /sim: kinematic
table: table8
episodes:
  count: 5
  jitter_cm: 5.0
  jitter_deg: 10.0
  noise_sd_cm: 1.0
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      env: ref24_many
      controller: cherroun2013,fwdo
