# A start / goal pair on floor_1 (sim.floor), written by
#   python -m sim.floor conf
name: floor_1_pair_05
map: ../floor_1.yaml
start:
  frame: map
  x_m: 19.725
  y_m: 11.775
  heading_deg: 60.9
goal:
  frame: map
  x_m: 3.175
  y_m: 7.975
  radius_m: 0.05
max_time_s: 600.0
