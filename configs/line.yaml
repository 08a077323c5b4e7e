# annloc experiment line: every config key at the value the experiment uses
# (src/annloc/experiments/line_experiment.cc reads them). `--config FILE` and
# `--set key=value` go over it; 'quick' holds the values of --quick runs; ~
# is a value derived as its comment says.
points: 46
headings: 72
extra_random: 40000
y_jitter_m: 0.03
test_poses: 1000
combined: false
encoding: sincos
scan_scale: symmetric
x_features: ~  # aligned for a 360-degree laser, else fourier
fourier_terms: ~  # 16 with aligned x_features, else 48 (32 in --quick)
x_network:
  hidden: [32]
  hidden_activation: SIGMOID_SYMMETRIC
  output_activation: SIGMOID_SYMMETRIC
  hidden_steepness: 0.5
  output_steepness: 0.5
  init: nguyen-widrow
  algorithm: rprop
  epochs: 3000
  batch_size: 0
  adam_learning_rate: 0.001
  keep_best: false
  seed_offset: 0
  threads: ~  # --threads
heading_network:
  hidden: [32]
  hidden_activation: SIGMOID_SYMMETRIC
  output_activation: SIGMOID_SYMMETRIC
  hidden_steepness: 0.5
  output_steepness: 0.5
  init: nguyen-widrow
  algorithm: rprop
  epochs: 500
  batch_size: 0
  adam_learning_rate: 0.001
  keep_best: false
  seed_offset: 0
  threads: ~  # --threads
live:
  duration_s: 150
  line_stops: 5
  line_passes: 1
  odometry_noise_scale: 1
  ekf: true

quick:
  points: 24
  headings: 24
  extra_random: 600
  test_poses: 300
  x_network:
    hidden: [16]
    epochs: 400
  heading_network:
    hidden: [16]
    epochs: 150
  live:
    duration_s: 45
    line_stops: 2
