# annloc experiment rotation: every config key at the value the experiment uses
# (src/annloc/experiments/rotation_experiment.cc reads them). `--config FILE` and
# `--set key=value` go over it; 'quick' holds the values of --quick runs; ~
# is a value derived as its comment says.
worlds: [arena, arena-items]  # --world W replaces the list
primary_world: ~  # arena-items when listed, else the last world
points: []
headings: 360
repeats: 24  # scans per heading: more lower the error; a larger network overfits instead
train_jitter_m: 0.08
test_headings: 360
test_jitter_m: 0.05
encoding: sincos
scan_scale: symmetric
network:
  hidden: [32]
  hidden_activation: SIGMOID_SYMMETRIC
  output_activation: SIGMOID_SYMMETRIC
  hidden_steepness: 0.5
  output_steepness: 0.5
  init: nguyen-widrow
  algorithm: rprop
  epochs: 800
  batch_size: 0
  adam_learning_rate: 0.001
  keep_best: false
  seed_offset: 0
  threads: ~  # --threads
live:
  duration_s: 30
  turns: 2
  odometry_noise_scale: 1

quick:
  headings: 180
  repeats: 4
  test_headings: 180
  network:
    hidden: [16]
    epochs: 200
  live:
    duration_s: 16
    turns: 1
