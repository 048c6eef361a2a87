# floor_1's first start / goal pair (sim.floor; its 20 pairs are conf/maps/floor_1/), written by
#   python -m sim.floor conf
name: floor_1
map: ../maps/floor_1.yaml
start:
  frame: map
  x_m: 21.575
  y_m: 13.175
  heading_deg: -72.5
goal:
  frame: map
  x_m: 14.225
  y_m: 5.425
  radius_m: 0.05
max_time_s: 600.0
