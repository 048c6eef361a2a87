# The ablation: fusion_wdo without the memory (no mode, so no boundary following; no turning cost, no
# movers seen, no watches): a reactive fusion of seeking and avoidance, tuned on its own (its own key).
defaults:
  - fusion_wdo
  - _self_
name: fusion_wdo_no_memory
label: Fusion-WDO without memory
colour: thistle
memory: false
params: tuned
