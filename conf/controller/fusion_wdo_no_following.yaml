# The ablation: fusion_wdo without boundary following, tuned on its own (its own tuning key).
defaults:
  - fusion_wdo
  - _self_
name: fusion_wdo_no_following
label: Fusion-WDO without boundary following
colour: orchid
boundary_following: false
params: tuned
