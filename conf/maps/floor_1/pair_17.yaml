# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_17
map: ../floor_1.yaml
start:
  frame: map
  x_m: 5.275
  y_m: 12.625
  heading_deg: 95.7
goal:
  frame: map
  x_m: 13.225
  y_m: 10.125
  radius_m: 0.05
max_time_s: 600.0
