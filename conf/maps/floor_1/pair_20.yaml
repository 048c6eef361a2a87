# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_20
map: ../floor_1.yaml
start:
  frame: map
  x_m: 4.975
  y_m: 13.425
  heading_deg: -144.2
goal:
  frame: map
  x_m: 20.375
  y_m: 13.125
  radius_m: 0.05
max_time_s: 600.0
