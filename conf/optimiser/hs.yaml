# pygmo's improved harmony search, one new harmony an evaluation, at the tuning group's budget like every tuner,
# its first population holding the untuned controller.  The same as optimiser=pygmo optimiser.name=ihs.
defaults:
  - /schema/optimiser@_here_: Pygmo
  - _self_
name: ihs
