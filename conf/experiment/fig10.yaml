# @package _global_
# Fig 10: Fuzzy-WDO (and the untuned T1-SFLS) among two moving obstacles, PyBullet.
defaults:
  - override /optimiser: wdo_tables
  - override /sim: pybullet
table: fig10
episodes:
  count: 5
  jitter_cm: 5.0
  jitter_deg: 10.0
  noise_sd_cm: 1.0
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      env: dynamic
      controller: t1sfls,fwdo
