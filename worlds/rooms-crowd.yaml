# The rooms world with two robots, three people and a cart the map does not
# show: a multi-robot scene for `annloc drive worlds/rooms-crowd.yaml`
# (one CARMEN log per robot and a view of every agent).
name: rooms-crowd
description: rooms with two robots, three walking people and a moved cart
map:
  yaml: rooms/map.yaml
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
robots:
  - name: scout
    start: [2.0, 6.0, 0]
    laser: {preset: "360", beams: 360, max_range: 8.0, noise: 0.01}
    path: [[17.5, 6.0], [2.0, 6.0]]
    laps: 2
  - name: rover
    start: [12.0, 3.0, 90]
    laser: {preset: sick, noise: 0.01}
    robot: {radius: 0.25, odometry_noise: {alpha1: 0.1, alpha2: 0.02, alpha3: 0.1, alpha4: 0.02}}
    pattern: spiral
people:
  - {name: ann, radius: 0.25, speed: 1.2, path: [[5.0, 5.5], [15.0, 5.5]]}
  - {name: bob, radius: 0.25, speed: 0.8, path: [[1.0, 8.0], [7.0, 8.0], [7.0, 10.8], [1.0, 10.8]]}
  - {name: cem, radius: 0.22, speed: 1.0, start: [3.0, 2.5]}
movables:
  - {name: cart, position: [10.0, 9.0], radius: 0.4}
