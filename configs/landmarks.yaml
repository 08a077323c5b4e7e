# annloc experiment landmarks: every config key at the value the experiment uses
# (src/annloc/experiments/landmarks_experiment.cc reads them). `--config FILE` and
# `--set key=value` go over it; 'quick' holds the values of --quick runs; ~
# is a value derived as its comment says.
per_room: 1000
headings: 1
test_per_room: 200
test_headings: 2
classifier:
  output: softmax
  features: shape
  fourier_terms: 16
  unknown_threshold: 0.8
  hidden: [32]
  hidden_activation: SIGMOID_SYMMETRIC
  output_activation: SOFTMAX
  hidden_steepness: 0.5
  output_steepness: 0.5
  init: nguyen-widrow
  algorithm: rprop
  epochs: 300
  batch_size: 0
  adam_learning_rate: 0.001
  keep_best: false
  seed_offset: 0
  threads: ~  # --threads
door_samples: 400
compare_sigmoid: true
compare_inputs: true
live_duration_s: 150

quick:
  per_room: 300
  test_per_room: 60
  classifier:
    epochs: 150
  door_samples: 100
  live_duration_s: 90
