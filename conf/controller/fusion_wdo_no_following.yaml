# The ablation: fusion_wdo without boundary following: the shipped values with one part taken away
# (params=tuned tunes it on its own, by its own key).
defaults:
  - fusion_wdo
  - _self_
name: fusion_wdo_no_following
label: Fusion-WDO without boundary following
colour: orchid
boundary_following: false
