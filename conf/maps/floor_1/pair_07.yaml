# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_07
map: ../floor_1.yaml
start:
  frame: map
  x_m: 15.125
  y_m: 13.525
  heading_deg: -39.0
goal:
  frame: map
  x_m: 23.075
  y_m: 11.075
  radius_m: 0.05
max_time_s: 600.0
