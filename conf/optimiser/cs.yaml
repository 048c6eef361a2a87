# NiaPy's cuckoo search, at the tuning group's budget like every tuner,
# its first population holding the untuned controller.  The same as optimiser=niapy optimiser.name=CuckooSearch.
defaults:
  - /schema/optimiser@_here_: NiaPy
  - _self_
name: CuckooSearch
