# The paper's Figs 13 and 14 (Table 7): the scenario of reference [23] with four
# obstacles.  Layout ours, scaled so the path is of the paper's order (173-183 cm).
name: ref23_four
figure: "Figs 13 and 14 (Table 7)"
arena: {width: 200, height: 200}
start: {x: 30, y: 30, heading_deg: 90}
goal: {x: 150, y: 150, radius: 6}
obstacles:
  - {type: circle, x: 40, y: 115, r: 8}
  - {type: circle, x: 115, y: 40, r: 8}
  - {type: circle, x: 85, y: 160, r: 8}
  - {type: circle, x: 160, y: 85, r: 8}
max_time_s: 60
