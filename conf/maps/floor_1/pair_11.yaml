# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_11
map: ../floor_1.yaml
start:
  frame: map
  x_m: 19.825
  y_m: 10.125
  heading_deg: 33.6
goal:
  frame: map
  x_m: 7.175
  y_m: 9.375
  radius_m: 0.05
max_time_s: 600.0
