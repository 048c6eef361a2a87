# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_10
map: ../floor_1.yaml
start:
  frame: map
  x_m: 10.875
  y_m: 14.675
  heading_deg: 138.4
goal:
  frame: map
  x_m: 11.175
  y_m: 4.625
  radius_m: 0.05
max_time_s: 600.0
