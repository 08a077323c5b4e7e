# Six rooms of different shape and size on both sides of a corridor, each
# joined to it by a 1 m door (Swords 2012, Fig. 4.17, distinct rooms for
# landmark recognition, made larger). 20 m x 12 m, 5 cm cells. Rooms are
# labelled by their interior polygons; door zones (1 m x 1 m around each
# gap) are labelled 'door: true' and scored separately.
name: rooms
description: six distinct rooms and a corridor, 20 m x 12 m, 5 cm cells
map:
  yaml: rooms/map.yaml
rooms:
  - {name: lab, polygon: [[0.6, 7.1], [7.9, 7.1], [7.9, 11.4], [0.6, 11.4]]}
  - {name: office, polygon: [[8.1, 7.1], [11.9, 7.1], [11.9, 11.4], [8.1, 11.4]]}
  - name: kitchen
    polygon: [[12.1, 7.1], [16.5, 7.1], [16.5, 9.0], [19.4, 9.0], [19.4, 11.4], [12.1, 11.4]]
  - {name: corridor, polygon: [[0.6, 5.1], [19.4, 5.1], [19.4, 6.9], [0.6, 6.9]]}
  - {name: hall, polygon: [[0.6, 0.6], [5.9, 0.6], [5.9, 4.9], [0.6, 4.9]]}
  - {name: storage, polygon: [[6.1, 0.6], [8.9, 0.6], [8.9, 4.9], [6.1, 4.9]]}
  - name: lounge
    polygon: [[9.1, 0.6], [16.14, 0.6], [19.4, 2.93], [19.4, 4.9], [9.1, 4.9]]
  - {name: door-hall, door: true, polygon: [[2.5, 4.5], [3.5, 4.5], [3.5, 5.5], [2.5, 5.5]]}
  - {name: door-storage, door: true, polygon: [[7.0, 4.5], [8.0, 4.5], [8.0, 5.5], [7.0, 5.5]]}
  - {name: door-lounge, door: true, polygon: [[13.0, 4.5], [14.0, 4.5], [14.0, 5.5], [13.0, 5.5]]}
  - {name: door-lab, door: true, polygon: [[3.0, 6.5], [4.0, 6.5], [4.0, 7.5], [3.0, 7.5]]}
  - {name: door-office, door: true, polygon: [[9.5, 6.5], [10.5, 6.5], [10.5, 7.5], [9.5, 7.5]]}
  - {name: door-kitchen, door: true, polygon: [[14.0, 6.5], [15.0, 6.5], [15.0, 7.5], [14.0, 7.5]]}
  - {name: door-lab-office, door: true, polygon: [[7.5, 9.0], [8.5, 9.0], [8.5, 10.0], [7.5, 10.0]]}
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
