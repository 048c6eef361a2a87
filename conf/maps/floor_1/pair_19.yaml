# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_19
map: ../floor_1.yaml
start:
  frame: map
  x_m: 9.225
  y_m: 12.625
  heading_deg: -139.5
goal:
  frame: map
  x_m: 21.325
  y_m: 10.225
  radius_m: 0.05
max_time_s: 600.0
