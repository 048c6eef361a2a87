# The IT2-SFLS tuned by the optimiser group's tuner (WDO by default), footprints included: the T1-SFLS's
# bounds (tuning.bounds) and each footprint within 0..0.95, with the same fitness and budget as fwdo.
# Reuses the newest finished tuning run with the same key; tunes first when there is none.
defaults:
  - /schema/controller@_here_: Type2Controller
  - _self_
name: it2_fwdo
label: IT2 Fuzzy-WDO
colour: darkred
params: tuned
