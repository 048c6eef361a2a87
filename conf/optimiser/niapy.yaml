# Any algorithm NiaPy lists, by name (CuckooSearch, GreyWolfOptimizer, ArtificialBeeColonyAlgorithm,
# HarmonySearch, SimulatedAnnealing, FireflyAlgorithm, BatAlgorithm, SineCosineAlgorithm, ...).
# At the tuning group's budget to the evaluation, the untuned controller in its first population;
# settings: the algorithm's own keyword arguments (optimiser.settings.pa=0.25).
defaults:
  - /schema/optimiser@_here_: NiaPy
  - _self_
name: CuckooSearch
