# The paper's Figs 11 and 12 (Table 7): the scenario of reference [23] (Faisal et al.
# 2013) with no obstacle.  Scaled so the path is of the paper's order (165-181 cm).
name: ref23_empty
figure: "Figs 11 and 12 (Table 7)"
arena: {width: 200, height: 200}
start: {x: 30, y: 30, heading_deg: 90}
goal: {x: 150, y: 150, radius: 6}
max_time_s: 60
