# pymoo's PSO, at the tuning group's budget like every tuner, its population seeded with the
# untuned controller too.
defaults:
  - /schema/optimiser@_here_: PSO
  - _self_
name: pso
