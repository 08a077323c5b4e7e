image: m.pgm
resolution: 0.05
origin: [-1.5, 2, 0.1]
negate: 1
occupied_thresh: 0.7
free_thresh: 0.2
mode: scale
