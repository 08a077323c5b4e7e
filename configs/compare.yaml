# annloc experiment compare: every config key at the value the experiment uses
# (src/annloc/experiments/compare_experiment.cc reads them). `--config FILE` and
# `--set key=value` go over it; 'quick' holds the values of --quick runs; ~
# is a value derived as its comment says.
worlds: [arena-items, rooms, willow]  # --world W replaces the list
methods: [dr, markov, mcl, ekf, ann, hybrid]
seeds: 20
scans: 80
scan_every: 4
path: loop
particles: 5000
beams: 60
mcl_recovery: true
tracking_stddev_m: 0.1
tracking_stddev_deg: 5
markov_max_cells: 2e+06
within_scans: 10
scoring:
  position_m: 0.5
  heading_deg: 10
  hold_scans: 10
hybrid:
  proposal_fraction: 0.3
  min_source_confidence: 0.5
  max_hypotheses: 4
  min_hypothesis_confidence: 0.02
  min_hypothesis_share: 0.1
  disagree_mass: 1e-09
  lost_hold_updates: 5
  lost_full_budget: true
  disagree_hold_updates: 0
  uncertain_confidence: 0.3
  settle_updates: 0
  settle_confidence: 0.9
  wake_likelihood_ratio: 0.25
  wake_updates: 2
test_poses: 200
lattice:
  spacing_m: 0.07
  headings: 1
  jitter_m: 0.05
  random_heading_offset: true
  margin_m: 0.1
  max_points: 200000
networks:
  regions: 0
  region_area_m2: 2.5
  method: kmeans
  overlap_m: 0.5
  classifier_hidden: []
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
  features: aligned
  fourier_terms: 8
  standardize: true

quick:
  worlds: [arena-items, rooms]
  seeds: 3
  scans: 40
  test_poses: 100
  lattice:
    spacing_m: 0.3
    headings: 2
    jitter_m: 0.1
    max_points: 1000
  networks:
    region_area_m2: 8
    classifier_algorithm: rprop
    classifier_batch_size: 0
    classifier_adam_learning_rate: 0.001
    hidden: [32]
    epochs: 300
