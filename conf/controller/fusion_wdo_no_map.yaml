# The ablation: fusion_wdo without its map (the rest of the memory kept): the shipped values with one part taken
# away (params=tuned tunes it on its own, by its own key).
defaults:
  - fusion_wdo
  - _self_
name: fusion_wdo_no_map
label: Fusion-WDO without the map
colour: plum
mapping: false
