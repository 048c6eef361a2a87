# The ablation: fusion_wdo without its map (the rest of the memory kept), tuned on its own (its own key).
defaults:
  - fusion_wdo
  - _self_
name: fusion_wdo_no_map
label: Fusion-WDO without the map
colour: plum
mapping: false
params: tuned
