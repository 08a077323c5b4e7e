# annloc experiment selection: every config key at the value the experiment uses
# (src/annloc/experiments/selection_experiment.cc reads them). `--config FILE` and
# `--set key=value` go over it; 'quick' holds the values of --quick runs; ~
# is a value derived as its comment says.
data: []
problems: ~  # every built-in problem; none when data is given
methods: [all]
activations: [all]
epochs: 2000
seeds: 1  # runs per cell, as the thesis' tables; more give medians (--set seeds=3)
hidden: 16
shard: 1/1
merge: []
max_cells: -1
beams: 36
rotation_headings: 240
line_points: 40
line_headings: 8

quick:
  activations: [LINEAR, SIGMOID, SIGMOID_SYMMETRIC, GAUSSIAN, ELLIOT_SYMMETRIC, SIN_SYMMETRIC, RELU]
  epochs: 200
  seeds: 1
  rotation_headings: 72
  line_points: 16
  line_headings: 4
