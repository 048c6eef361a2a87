# @package _global_
# Table 8 (Figs 15-16): Fuzzy-WDO against our re-implementation of reference [24].
defaults:
  - _on_every_core
  - override /tuning: tables
  - override /episodes: paper
  - override /sim: kinematic
tables: [table8]
figures: false  # the report draws the figures it shows
episodes:
  held_out: 50  # each controller also on 50 + 50 held-out benchmark arenas (sparse, dense)
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      env: ref24_many
      controller: cherroun2013,fwdo,fwdo_arena
