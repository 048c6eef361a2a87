# @package _global_
# Table 9 (Figs 18, 19): the 'real robot' runs, here PyBullet with the khepera_real profile.
defaults:
  - _on_every_core
  - override /tuning: tables
  - override /episodes: paper
  - override /sim: pybullet_real
tables: [table9]
figures: false  # the report draws the figures it shows
episodes:
  held_out: 50  # each controller also on 50 + 50 held-out benchmark arenas (sparse, dense)
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      env: obstacles,walls
      controller: t1sfls,fwdo,fwdo_arena
