# @package _global_
# WDO against pymoo's PSO, GA, DE and CMA-ES at equal budgets (same training task,
# same seeds, same validation pool, each population seeded with the untuned controller).
defaults:
  - override /tuning: tables
task: tune
tables: [tuners]
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      optimiser: wdo,pso,ga,de,cmaes
