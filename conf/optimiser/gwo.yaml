# pygmo's grey wolf optimizer, at the tuning group's budget like every tuner,
# its first population holding the untuned controller.  The same as optimiser=pygmo optimiser.name=gwo.
defaults:
  - /schema/optimiser@_here_: Pygmo
  - _self_
name: gwo
