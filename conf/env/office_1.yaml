# A 6 m x 6 m office of rooms and doorways, drawn by sim.generate_office(1); written by
#   python -c "import sim.generate as g; print(g.office_file(1), end='')" > conf/env/office_1.yaml
name: office_1
arena: {width: 600.0, height: 600.0}
start: {x: 510.06, y: 485.65, heading_deg: 79.17}
goal: {x: 26.07, y: 108.07, radius: 5.0}
obstacles:
- {type: circle, x: 542.0, y: 101.6, r: 6.36}
- {type: circle, x: 328.4, y: 260.02, r: 10.59}
- {type: circle, x: 546.43, y: 335.46, r: 7.72}
- {type: box, x: 200.71, y: 29.28, w: 58.57, h: 3.0, angle_deg: 90.0}
- {type: box, x: 200.71, y: 144.9, w: 67.5, h: 3.0, angle_deg: 90.0}
- {type: box, x: 32.16, y: 178.65, w: 64.32, h: 3.0, angle_deg: 0.0}
- {type: box, x: 156.69, y: 178.65, w: 88.03, h: 3.0, angle_deg: 0.0}
- {type: box, x: 427.03, y: 89.32, w: 178.65, h: 3.0, angle_deg: 90.0}
- {type: box, x: 227.39, y: 178.65, w: 53.36, h: 3.0, angle_deg: 0.0}
- {type: box, x: 365.59, y: 178.65, w: 122.87, h: 3.0, angle_deg: 0.0}
- {type: box, x: 445.63, y: 178.65, w: 37.21, h: 3.0, angle_deg: 0.0}
- {type: box, x: 564.0, y: 178.65, w: 72.0, h: 3.0, angle_deg: 0.0}
- {type: box, x: 200.71, y: 302.78, w: 248.27, h: 3.0, angle_deg: 90.0}
- {type: box, x: 63.2, y: 426.92, w: 126.39, h: 3.0, angle_deg: 0.0}
- {type: box, x: 192.12, y: 426.92, w: 17.19, h: 3.0, angle_deg: 0.0}
- {type: box, x: 427.03, y: 240.23, w: 123.16, h: 3.0, angle_deg: 90.0}
- {type: box, x: 427.03, y: 398.88, w: 56.07, h: 3.0, angle_deg: 90.0}
- {type: box, x: 227.29, y: 426.92, w: 53.15, h: 3.0, angle_deg: 0.0}
- {type: box, x: 369.71, y: 426.92, w: 114.64, h: 3.0, angle_deg: 0.0}
- {type: box, x: 513.51, y: 426.92, w: 172.97, h: 3.0, angle_deg: 0.0}
- {type: box, x: 200.71, y: 513.46, w: 173.08, h: 3.0, angle_deg: 90.0}
- {type: box, x: 427.03, y: 480.04, w: 106.24, h: 3.0, angle_deg: 90.0}
- {type: box, x: 427.03, y: 591.09, w: 17.83, h: 3.0, angle_deg: 90.0}
max_time_s: 300.0
