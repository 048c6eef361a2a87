# @package _global_
# Tables 10-11: simulation against experiment on the same arenas: kinematic ideal
# against PyBullet khepera_real, path length (10) and time (11), per controller.
defaults:
  - _on_every_core
  - override /tuning: tables
  - override /episodes: paper
tables: [tables10_11]
figures: false  # the report draws the figures it shows
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      env: obstacles,walls
      controller: t1sfls,fwdo
      sim: kinematic,pybullet_real
