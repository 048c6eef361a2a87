# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_13
map: ../floor_1.yaml
start:
  frame: map
  x_m: 11.775
  y_m: 2.575
  heading_deg: -58.0
goal:
  frame: map
  x_m: 5.225
  y_m: 11.225
  radius_m: 0.05
max_time_s: 600.0
