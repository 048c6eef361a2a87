# pymoo's GA, at the tuning group's budget like every tuner, its population seeded with the
# untuned controller too.
defaults:
  - /schema/optimiser@_here_: GA
  - _self_
name: ga
