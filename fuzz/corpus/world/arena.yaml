# The thesis' vacant arena (Swords 2012, Fig. 4.1): a walled 10 m x 10 m
# square, 5 cm cells, nothing inside. Used for the rotation experiments.
name: arena
description: vacant walled 10 m x 10 m arena, 5 cm cells
map:
  image: fuzz.pgm
  size: [10.0, 10.0]
  origin: [0.0, 0.0, 0.0]
laser:
  preset: "360"
  beams: 360
  max_range: 8.0
  noise: 0.01
robot:
  radius: 0.2
  max_linear_speed: 0.5
  max_angular_speed: 1.5
  dt: 0.1
