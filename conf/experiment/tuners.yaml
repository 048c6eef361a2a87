# @package _global_
# WDO against pymoo's PSO, GA, DE and CMA-ES at equal budgets (same training task,
# same seeds, same validation pool, each population seeded with the untuned controller).
defaults:
  - _on_every_core
  - override /tuning: tables
task: tune
tables: [tuners]
figures: false  # the report draws the figures it shows
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      optimiser: wdo,pso,ga,de,cmaes
