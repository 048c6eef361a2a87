# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_04
map: ../floor_1.yaml
start:
  frame: map
  x_m: 1.375
  y_m: 6.025
  heading_deg: -126.0
goal:
  frame: map
  x_m: 13.075
  y_m: 9.825
  radius_m: 0.05
max_time_s: 600.0
