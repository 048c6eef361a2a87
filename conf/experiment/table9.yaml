# @package _global_
# Table 9 (Figs 18, 19): the 'real robot' runs, here PyBullet with the khepera_real profile.
defaults:
  - _on_every_core
  - override /tuning: tables
  - override /episodes: paper
  - override /sim: pybullet_real
tables: [table9]
figures: false  # the report draws the figures it shows
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      env: obstacles,walls
      controller: t1sfls,fwdo
