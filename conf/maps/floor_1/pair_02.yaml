# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_02
map: ../floor_1.yaml
start:
  frame: map
  x_m: 9.075
  y_m: 12.925
  heading_deg: -112.4
goal:
  frame: map
  x_m: 20.525
  y_m: 11.575
  radius_m: 0.05
max_time_s: 600.0
