# pygmo's artificial bee colony, at the tuning group's budget like every tuner,
# its first population holding the untuned controller.  The same as optimiser=pygmo optimiser.name=bee_colony.
defaults:
  - /schema/optimiser@_here_: Pygmo
  - _self_
name: bee_colony
