# @package _global_
# Every paper table (4-11) in one sweep: all paper arenas x the controllers they compare x
# simulation (kinematic ideal) and 'experiment' (PyBullet khepera_real).  The report picks each
# table's cells from these runs: python -m pipeline task=report.
defaults:
  - _on_every_core
  - override /tuning: tables
  - override /episodes: paper
tables: [tables4_5, table6, fig10, table7, table8, table9, tables10_11]
figures: false  # the report draws the figures it shows
episodes:
  held_out: 50  # each controller also on 50 + 50 held-out benchmark arenas (sparse, dense)
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      env: obstacles,walls,dynamic,ref23_empty,ref23_four,ref24_many
      controller: t1sfls,fwdo,fwdo_arena,fwdo_paper,faisal2013,cherroun2013
      sim: kinematic,pybullet_real
