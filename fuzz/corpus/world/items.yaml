name: t
description: fuzz seed
map:
  image: fuzz.pgm
  size: [0.4, 0.4]
  origin: [0, 0, 0]
items:
  - {name: box, pose: [0.2, 0.2, 30], size: [0.1, 0.05]}
  - {name: can, pose: [0.1, 0.3, 0], radius: 0.04}
rooms:
  - {name: a, polygon: [[0, 0], [0.2, 0], [0.2, 0.4], [0, 0.4]]}
laser:
  preset: "360"
  beams: 36
  max_range: 4.0
  noise: 0.01
robot:
  radius: 0.05
  dt: 0.1
