# A 6 m x 6 m office of rooms and doorways, drawn by sim.generate_office(3); written by
#   python -c "import sim.generate as g; print(g.office_file(3), end='')" > conf/env/office_3.yaml
name: office_3
arena: {width: 600.0, height: 600.0}
start: {x: 437.23, y: 569.83, heading_deg: 169.4}
goal: {x: 103.05, y: 127.0, radius: 5.0}
obstacles:
- {type: circle, x: 555.01, y: 65.68, r: 8.68}
- {type: box, x: 175.14, y: 67.09, w: 134.18, h: 3.0, angle_deg: 90.0}
- {type: box, x: 175.14, y: 207.85, w: 20.45, h: 3.0, angle_deg: 90.0}
- {type: box, x: 37.67, y: 218.08, w: 75.34, h: 3.0, angle_deg: 0.0}
- {type: box, x: 151.29, y: 218.08, w: 47.7, h: 3.0, angle_deg: 0.0}
- {type: box, x: 384.21, y: 25.89, w: 51.79, h: 3.0, angle_deg: 90.0}
- {type: box, x: 384.21, y: 166.13, w: 103.88, h: 3.0, angle_deg: 90.0}
- {type: box, x: 247.88, y: 218.08, w: 145.48, h: 3.0, angle_deg: 0.0}
- {type: box, x: 374.93, y: 218.08, w: 18.56, h: 3.0, angle_deg: 0.0}
- {type: box, x: 492.1, y: 218.08, w: 215.79, h: 3.0, angle_deg: 0.0}
- {type: box, x: 175.14, y: 311.5, w: 186.85, h: 3.0, angle_deg: 90.0}
- {type: box, x: 22.05, y: 404.93, w: 44.1, h: 3.0, angle_deg: 0.0}
- {type: box, x: 135.85, y: 404.93, w: 78.58, h: 3.0, angle_deg: 0.0}
- {type: box, x: 384.21, y: 251.78, w: 67.41, h: 3.0, angle_deg: 90.0}
- {type: box, x: 384.21, y: 378.85, w: 52.15, h: 3.0, angle_deg: 90.0}
- {type: box, x: 229.92, y: 404.93, w: 109.56, h: 3.0, angle_deg: 0.0}
- {type: box, x: 362.85, y: 404.93, w: 42.73, h: 3.0, angle_deg: 0.0}
- {type: box, x: 441.21, y: 404.93, w: 114.0, h: 3.0, angle_deg: 0.0}
- {type: box, x: 571.98, y: 404.93, w: 56.03, h: 3.0, angle_deg: 0.0}
- {type: box, x: 175.14, y: 502.46, w: 195.07, h: 3.0, angle_deg: 90.0}
- {type: box, x: 384.21, y: 502.46, w: 195.07, h: 3.0, angle_deg: 90.0}
- {type: box, x: 76.42, y: 499.92, w: 47.94, h: 31.68, angle_deg: 90.0}
- {type: box, x: 248.44, y: 510.2, w: 44.52, h: 27.87, angle_deg: 90.0}
- {type: box, x: 314.0, y: 534.01, w: 56.84, h: 28.23, angle_deg: 0.0}
max_time_s: 300.0
