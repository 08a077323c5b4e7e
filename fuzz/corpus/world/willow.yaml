# The Willow Garage office floor (ROS navigation_stage map, 0.1 m cells,
# 58.4 m x 52.6 m; see willow/PROVENANCE.md). Unknown cells (outside the
# building) stop rays like walls, as in Stage.
name: willow
description: Willow Garage office floor, ROS navigation_stage map, 0.1 m cells
map:
  yaml: willow/map.yaml
laser:
  preset: "360"
  beams: 360
  max_range: 10.0
  noise: 0.01
robot:
  radius: 0.25
  max_linear_speed: 0.8
  max_angular_speed: 1.5
  dt: 0.1
