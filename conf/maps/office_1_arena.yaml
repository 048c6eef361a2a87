name: office_1
map: office_1.yaml
start:
  frame: map
  x_m: 5.1006
  y_m: 4.8565
  heading_deg: 79.17
goal:
  frame: map
  x_m: 0.2607
  y_m: 1.0807
  radius_m: 0.05
max_time_s: 300.0
