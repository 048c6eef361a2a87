# @package _global_
# Table 7 (Figs 11-14): Fuzzy-WDO against our re-implementation of reference [23].
defaults:
  - _on_every_core
  - override /tuning: tables
  - override /episodes: paper
  - override /sim: kinematic
tables: [table7]
figures: false  # the report draws the figures it shows
episodes:
  held_out: 50  # each controller also on 50 + 50 held-out benchmark arenas (sparse, dense)
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      env: ref23_empty,ref23_four
      controller: faisal2013,fwdo,fwdo_arena
