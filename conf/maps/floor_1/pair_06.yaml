# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_06
map: ../floor_1.yaml
start:
  frame: map
  x_m: 9.275
  y_m: 4.875
  heading_deg: 168.3
goal:
  frame: map
  x_m: 1.525
  y_m: 10.575
  radius_m: 0.05
max_time_s: 600.0
