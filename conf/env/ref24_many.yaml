# The paper's Figs 15 and 16 (Table 8): the scenario of reference [24] (Cherroun and
# Boumehraz 2013) with many obstacles.  Layout ours, scaled so the path is of the
# paper's order (84-91 cm).
name: ref24_many
figure: "Figs 15 and 16 (Table 8)"
arena: {width: 200, height: 200}
start: {x: 50, y: 50, heading_deg: 45}
goal: {x: 120, y: 110, radius: 6}
obstacles:
  - {type: circle, x: 60, y: 120, r: 6}
  - {type: circle, x: 110, y: 50, r: 6}
  - {type: circle, x: 150, y: 80, r: 6}
  - {type: circle, x: 85, y: 160, r: 6}
  - {type: circle, x: 160, y: 150, r: 6}
  - {type: circle, x: 30, y: 160, r: 5}
  - {type: circle, x: 170, y: 30, r: 5}
max_time_s: 60
