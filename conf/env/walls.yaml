# The paper's Figs 9 and 19 (Tables 6 and 9): navigation between walls on the
# 250 x 250 cm platform, start (50, 50), goal (250, 200).  The paper's goal lies on the
# platform's edge; here the arena is 265 cm wide, so the goal sits 15 cm from the right
# wall.  The walls are ours (the paper shows only a picture); chosen so that the untuned
# T1-SFLS reaches the goal, as it does in the paper (tests/test_paper_arenas.py).
name: walls
figure: "Figs 9 and 19 (Tables 6, 9)"
arena: {width: 265, height: 250}
start: {x: 50, y: 50, heading_deg: 30}
goal: {x: 250, y: 200, radius: 6}
obstacles:
  - {type: wall, from: [120, 0], to: [120, 70], thickness: 3}
  - {type: wall, from: [190, 250], to: [190, 170], thickness: 3}
max_time_s: 60
