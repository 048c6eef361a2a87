# The paper's Figs 8 and 18 (Tables 6 and 9): navigation between obstacles on the
# 250 x 250 cm platform, start (175, 100), goal (0, 200).  The paper's goal lies on the
# platform's edge; here every x is shifted by +25 cm inside a 275 cm wide arena, so the
# goal sits 25 cm from the left wall and the robot (radius 6.5 cm) can reach it.
# The layout is ours (the paper shows only a picture); chosen so that the untuned
# T1-SFLS reaches the goal, as it does in the paper (tests/test_paper_arenas.py).
name: obstacles
figure: "Figs 8 and 18 (Tables 6, 9)"
arena: {width: 275, height: 250}
start: {x: 200, y: 100, heading_deg: 150}
goal: {x: 25, y: 200, radius: 6}
obstacles:
  - {type: circle, x: 140, y: 180, r: 10}
  - {type: box, x: 110, y: 95, w: 20, h: 20, angle_deg: 20}
  - {type: circle, x: 80, y: 215, r: 8}
max_time_s: 60
