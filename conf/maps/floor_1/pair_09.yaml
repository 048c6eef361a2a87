# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_09
map: ../floor_1.yaml
start:
  frame: map
  x_m: 1.475
  y_m: 9.925
  heading_deg: -141.4
goal:
  frame: map
  x_m: 11.725
  y_m: 11.225
  radius_m: 0.05
max_time_s: 600.0
