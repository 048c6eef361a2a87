# @package _global_
# Fig 10: Fuzzy-WDO (and the untuned T1-SFLS) among two moving obstacles, PyBullet.
defaults:
  - _on_every_core
  - override /tuning: tables
  - override /episodes: paper
  - override /sim: pybullet
tables: [fig10]
figures: false  # the report draws the figures it shows
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      env: dynamic
      controller: t1sfls,fwdo
