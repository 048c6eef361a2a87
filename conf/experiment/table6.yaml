# @package _global_
# Table 6 (Figs 8, 9): T1-SFLS against Fuzzy-WDO in simulation, path length and time.
# Each cell: 5 episodes (jittered starts, 1 cm sensor noise), mean and spread.
defaults:
  - _on_every_core
  - override /tuning: tables
  - override /episodes: paper
  - override /sim: kinematic
tables: [table6]
figures: false  # the report draws the figures it shows
episodes:
  held_out: 50  # each controller also on 50 + 50 held-out benchmark arenas (sparse, dense)
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      env: obstacles,walls
      controller: t1sfls,fwdo,fwdo_arena
