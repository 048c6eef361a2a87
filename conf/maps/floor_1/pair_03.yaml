# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_03
map: ../floor_1.yaml
start:
  frame: map
  x_m: 11.825
  y_m: 13.675
  heading_deg: -81.0
goal:
  frame: map
  x_m: 11.375
  y_m: 1.825
  radius_m: 0.05
max_time_s: 600.0
