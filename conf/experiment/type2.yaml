# @package _global_
# The field's first question: does an interval type-2 controller beat type-1 under sensor noise?
# The paper's rules on type-1 and on interval type-2 bells, hand-set (t1sfls, it2sfls) and tuned by WDO
# at equal budget (fwdo, it2_fwdo: the same tuning group, seeds and pools, on the ideal robot), on the
# benchmark's held-out levels: kinematic at four sensor-noise levels (sim=kinematic, noise_2cm,
# noise_5cm, noise_10cm) and under PyBullet with the khepera_real profile (sim=pybullet_real).  The
# report tables the success per level and condition with intervals, and IT2 against T1 with an exact
# McNemar test on the same arenas.
defaults:
  - _on_every_core
  - override /tuning: tables
task: suite
tables: [type2]
suite:
  benchmark: true
  count: 100
  physics: 0
figures: false  # the report draws the figures it shows
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      controller: t1sfls,it2sfls,fwdo,it2_fwdo
      sim: kinematic,noise_2cm,noise_5cm,noise_10cm,pybullet_real
      suite.level: sparse,dense,cluttered,trap,moving,narrow,office,crowd
