# The paper's Fig 10: two moving obstacles crossing the way between start and goal.
# Layout ours; the untuned T1-SFLS reaches the goal (tests/test_paper_arenas.py).
name: dynamic
figure: "Fig 10"
arena: {width: 250, height: 250}
start: {x: 40, y: 40, heading_deg: 45}
goal: {x: 210, y: 210, radius: 6}
moving:
  - {type: circle, r: 8, waypoints: [[30, 150], [150, 150]], speed: 5, mode: pingpong}
  - {type: circle, r: 8, waypoints: [[150, 30], [150, 140]], speed: 5, mode: pingpong}
max_time_s: 60
