# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_15
map: ../floor_1.yaml
start:
  frame: map
  x_m: 22.025
  y_m: 9.975
  heading_deg: 143.2
goal:
  frame: map
  x_m: 14.175
  y_m: 8.175
  radius_m: 0.05
max_time_s: 600.0
