# pymoo's DE, at the tuning group's budget like every tuner, its population seeded with the
# untuned controller too.
defaults:
  - /schema/optimiser@_here_: DE
  - _self_
name: de
