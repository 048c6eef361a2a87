# The ablation: fusion_wdo without the fuzzy system's goal input (the detour held at 0): the shipped values with one part taken away
# (params=tuned tunes it on its own, by its own key).
defaults:
  - fusion_wdo
  - _self_
name: fusion_wdo_no_goal
label: Fusion-WDO without the goal input
colour: plum
goal_input: false
