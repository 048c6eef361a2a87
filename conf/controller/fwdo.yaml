# Fuzzy-WDO: the T1-SFLS tuned by the optimiser group's tuner (rollout fitness by default).
# Reuses the newest finished tuning run with the same key; tunes first when there is none.
# controller.params_from=RUN_ID takes the tuned parameters of any run instead.
defaults:
  - /schema/controller@_here_: FuzzyController
  - _self_
name: fwdo
label: Fuzzy-WDO
colour: red
params: tuned
