# A 6 m x 6 m office of rooms and doorways, drawn by sim.generate_office(2); written by
#   python -c "import sim.generate as g; print(g.office_file(2), end='')" > conf/env/office_2.yaml
name: office_2
arena: {width: 600.0, height: 600.0}
start: {x: 138.03, y: 41.79, heading_deg: 43.3}
goal: {x: 485.94, y: 485.75, radius: 5.0}
obstacles:
- {type: circle, x: 54.87, y: 438.51, r: 7.01}
- {type: box, x: 185.7, y: 49.7, w: 99.39, h: 3.0, angle_deg: 90.0}
- {type: box, x: 185.7, y: 186.91, w: 63.89, h: 3.0, angle_deg: 90.0}
- {type: box, x: 37.05, y: 218.85, w: 74.09, h: 3.0, angle_deg: 0.0}
- {type: box, x: 164.49, y: 218.85, w: 42.42, h: 3.0, angle_deg: 0.0}
- {type: box, x: 387.91, y: 20.05, w: 40.1, h: 3.0, angle_deg: 90.0}
- {type: box, x: 387.91, y: 156.87, w: 123.96, h: 3.0, angle_deg: 90.0}
- {type: box, x: 286.8, y: 218.85, w: 202.21, h: 3.0, angle_deg: 0.0}
- {type: box, x: 428.23, y: 218.85, w: 80.64, h: 3.0, angle_deg: 0.0}
- {type: box, x: 561.1, y: 218.85, w: 77.8, h: 3.0, angle_deg: 0.0}
- {type: box, x: 185.7, y: 249.38, w: 61.05, h: 3.0, angle_deg: 90.0}
- {type: box, x: 185.7, y: 361.35, w: 28.33, h: 3.0, angle_deg: 90.0}
- {type: box, x: 92.85, y: 375.51, w: 185.7, h: 3.0, angle_deg: 0.0}
- {type: box, x: 387.91, y: 260.41, w: 83.12, h: 3.0, angle_deg: 90.0}
- {type: box, x: 387.91, y: 365.22, w: 20.59, h: 3.0, angle_deg: 90.0}
- {type: box, x: 233.24, y: 375.51, w: 95.09, h: 3.0, angle_deg: 0.0}
- {type: box, x: 362.73, y: 375.51, w: 50.35, h: 3.0, angle_deg: 0.0}
- {type: box, x: 493.95, y: 375.51, w: 212.09, h: 3.0, angle_deg: 0.0}
- {type: box, x: 185.7, y: 390.69, w: 30.35, h: 3.0, angle_deg: 90.0}
- {type: box, x: 185.7, y: 526.77, w: 146.46, h: 3.0, angle_deg: 90.0}
- {type: box, x: 387.91, y: 446.89, w: 142.75, h: 3.0, angle_deg: 90.0}
- {type: box, x: 387.91, y: 584.16, w: 31.69, h: 3.0, angle_deg: 90.0}
- {type: box, x: 274.45, y: 111.89, w: 54.48, h: 37.53, angle_deg: 90.0}
- {type: box, x: 92.62, y: 313.87, w: 40.91, h: 28.65, angle_deg: 0.0}
- {type: box, x: 39.47, y: 314.69, w: 55.91, h: 53.41, angle_deg: 0.0}
max_time_s: 300.0
