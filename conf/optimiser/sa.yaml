# pygmo's simulated annealing, its cooling schedule fitted to the budget, at the tuning group's budget like every tuner,
# its first population holding the untuned controller.  The same as optimiser=pygmo optimiser.name=simulated_annealing.
defaults:
  - /schema/optimiser@_here_: Pygmo
  - _self_
name: simulated_annealing
