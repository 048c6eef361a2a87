# office_1 as a ROS map_server occupancy grid of 2 cm cells.  The map (conf/maps/office_1.yaml and .pgm,
# with start and goal in the map's frame as conf/maps/office_1_arena.yaml gives them), all three written by
#   python -m pipeline task=export_map env=office_1 export.out=conf/maps export.cell_cm=2
name: office_1_map
map: ../maps/office_1.yaml
start: {frame: map, x_m: 5.1006, y_m: 4.8565, heading_deg: 79.17}
goal: {frame: map, x_m: 0.2607, y_m: 1.0807, radius_m: 0.05}
max_time_s: 300
