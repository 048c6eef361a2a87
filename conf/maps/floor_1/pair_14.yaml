# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_14
map: ../floor_1.yaml
start:
  frame: map
  x_m: 2.425
  y_m: 12.275
  heading_deg: -102.2
goal:
  frame: map
  x_m: 14.125
  y_m: 9.425
  radius_m: 0.05
max_time_s: 600.0
