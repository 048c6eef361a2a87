# @package _global_
# WDO against pymoo's PSO, GA, DE and CMA-ES at equal budgets (same training task,
# same seeds, same validation pool, each population seeded with the untuned controller).
defaults:
  - override /optimiser: wdo_tables
task: tune
table: tuners
hydra:
  mode: MULTIRUN
  sweeper:
    params:
      optimiser.name: wdo,pso,ga,de,cmaes
