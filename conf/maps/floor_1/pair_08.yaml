# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_08
map: ../floor_1.yaml
start:
  frame: map
  x_m: 1.475
  y_m: 14.925
  heading_deg: 152.7
goal:
  frame: map
  x_m: 1.625
  y_m: 6.175
  radius_m: 0.05
max_time_s: 600.0
