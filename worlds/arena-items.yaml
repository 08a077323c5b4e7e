# The arena with items (Swords 2012, Fig. 4.4): the same walls plus six
# obstacles placed so that no rotation or reflection of the arena maps the
# view onto itself.
name: arena-items
description: the 10 m x 10 m arena with six asymmetrically placed items
map:
  image: arena/arena.pgm
  size: [10.0, 10.0]
  origin: [0.0, 0.0, 0.0]
items:
  - {name: crate, shape: rectangle, pose: [2.5, 7.0, 0], size: [1.2, 0.6]}
  - {name: table, shape: rectangle, pose: [7.2, 6.5, 30], size: [1.5, 0.8]}
  - {name: shelf, shape: rectangle, pose: [8.8, 1.6, 90], size: [2.0, 0.4]}
  - {name: drum, shape: circle, pose: [3.0, 2.5, 0], radius: 0.35}
  - {name: pillar, shape: circle, pose: [6.0, 3.2, 0], radius: 0.2}
  - {name: bin, shape: circle, pose: [1.2, 4.6, 0], radius: 0.25}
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
