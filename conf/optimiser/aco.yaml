# pygmo's extended ant colony optimization (gaco), each population evaluated at once, at the tuning group's budget like every tuner,
# its first population holding the untuned controller.  The same as optimiser=pygmo optimiser.name=gaco.
defaults:
  - /schema/optimiser@_here_: Pygmo
  - _self_
name: gaco
