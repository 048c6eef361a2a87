# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_12
map: ../floor_1.yaml
start:
  frame: map
  x_m: 11.775
  y_m: 8.025
  heading_deg: 118.6
goal:
  frame: map
  x_m: 21.925
  y_m: 10.325
  radius_m: 0.05
max_time_s: 600.0
