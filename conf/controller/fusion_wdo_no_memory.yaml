# The ablation: fusion_wdo without the memory (no mode, so no boundary following; no turning cost, no
# movers seen, no watches): a reactive fusion of seeking and avoidance: the shipped values with one part taken
# away (params=tuned tunes it on its own, by its own key).
defaults:
  - fusion_wdo
  - _self_
name: fusion_wdo_no_memory
label: Fusion-WDO without memory
colour: thistle
memory: false
