# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_16
map: ../floor_1.yaml
start:
  frame: map
  x_m: 16.075
  y_m: 6.175
  heading_deg: -41.4
goal:
  frame: map
  x_m: 8.025
  y_m: 13.175
  radius_m: 0.05
max_time_s: 600.0
