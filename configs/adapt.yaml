# annloc experiment adapt: every config key at the value the experiment uses
# (src/annloc/experiments/adapt_experiment.cc reads them). `--config FILE` and
# `--set key=value` go over it; 'quick' holds the values of --quick runs; ~
# is a value derived as its comment says.
lattice:
  spacing_m: 0.1
  headings: 2
  jitter_m: 0.05
  random_heading_offset: true
  margin_m: 0.1
  max_points: 40000
networks:
  regions: 9
  region_area_m2: 2.5
  method: kmeans
  overlap_m: 0.5
  classifier_hidden: [64]
  classifier_epochs: 200
  classifier_algorithm: adam
  classifier_batch_size: 256
  classifier_adam_learning_rate: 0.005
  tie_margin: 0.3
  max_alternatives: 2
  classifier_features: same
  classifier_fourier_terms: 0
  min_alternative_probability: 0.02
  hidden: [64]
  epochs: 800
  algorithm: rprop
  batch_size: 0
  adam_learning_rate: 0.001
  consistency_stddev_m: 0.5
  heading_augment: 0
  features: ~  # the world's laser: aligned for 360 degrees, else ranges
  fourier_terms: 8
  standardize: ~  # true for a 360-degree laser
item: ""
shift_m: []
live:
  path: loop
  laps: 2
  duration_s: 240
adapt:
  recent: 32
  reservoir: 64
  steps_per_scan: 2
  classifier: true
  algorithm: rprop
  learning_rate: 0.05
  rprop_delta_zero: 0.01
  rprop_delta_max: 0.5
  learn_every: 1
test_samples: 300

quick:
  lattice:
    spacing_m: 0.3
    jitter_m: 0.1
    max_points: 1000
  networks:
    region_area_m2: 8
    classifier_hidden: [32]
    classifier_algorithm: rprop
    classifier_batch_size: 0
    classifier_adam_learning_rate: 0.001
    hidden: [32]
    epochs: 300
  live:
    duration_s: 60
  test_samples: 100
