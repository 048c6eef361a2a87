# Fuzzy-WDO under the paper's own protocol: tuned on the very arena the job then drives (from
# tuning.training.starts_per_arena jittered starts), the winner the best training cost, no
# held-out validation.  fwdo is the held-out protocol; the two side by side show what tuning in
# the arena buys there and costs elsewhere.
defaults:
  - /schema/controller@_here_: FuzzyController
  - _self_
name: fwdo_arena
label: Fuzzy-WDO (in-arena)
colour: darkorange
params: tuned
tune_on: job_arena
