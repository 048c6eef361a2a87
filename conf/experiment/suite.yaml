# @package _global_
# Beyond the paper: T1-SFLS against Fuzzy-WDO on 50 sparse and 50 dense generated arenas
# (held out from tuning and validation), per sensor model, over three WDO seeds
# (each seed its own tuning).  The report gives success, collision and timeout rates with 95 %
# intervals, the median path ratio to T1-SFLS on arenas both reach, path / optimal and SPL.
defaults:
  - _on_every_core
  - override /tuning: tables
  - override /sim: kinematic
task: suite
tables: [suite]
suite:
  count: 50
# Each job seed (0, 1, 2) is one tuning (WDO seeds seed + 0, 10, 20, the winner picked on the
# validation pool): the spread over those three is the spread over WDO seeds.
figures: false  # the report draws the figures it shows
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      controller: t1sfls,fwdo
      sensors: groups,narrow,paper_literal
      suite.level: sparse,dense
      seed: 0,1,2
