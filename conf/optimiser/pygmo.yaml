# Any single-objective algorithm of pygmo (ESA), by name: gaco (ant colony), simulated_annealing, gwo,
# bee_colony, ihs (harmony search), sade, pso, pso_gen, de, de1220, sga, sea, cmaes, xnes, compass_search.
# At the tuning group's budget to the evaluation, its first population holding the untuned controller;
# settings: the algorithm's own keyword arguments (optimiser.settings.ker=20).
defaults:
  - /schema/optimiser@_here_: Pygmo
  - _self_
name: gaco
