# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_18
map: ../floor_1.yaml
start:
  frame: map
  x_m: 3.125
  y_m: 14.975
  heading_deg: -114.8
goal:
  frame: map
  x_m: 7.625
  y_m: 4.225
  radius_m: 0.05
max_time_s: 600.0
