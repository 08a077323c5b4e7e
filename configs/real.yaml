# annloc experiment real: every config key at the value the experiment uses
# (src/annloc/experiments/real_experiment.cc reads them). `--config FILE` and
# `--set key=value` go over it; 'quick' holds the values of --quick runs; ~
# is a value derived as its comment says.
datasets_dir: ""  # "": $ANNLOC_DATASETS_DIR, an installed share/annloc/data, else data/
# Buildings: shipped names (all, intel-lab, aces, mit-csail) or corrected
# CARMEN logs, comma-separated; a raw log and its pairing for a single log.
dataset: all
raw_log: ""
pairing: ""
max_scans: 0  # scans read per log (0: all)
# The map at the reference poses.
resolution: 0.05  # m per cell
map_max_range: 20  # m
# Held-out trajectory segments: index % holdout_every == holdout_offset.
segments: 10
holdout_every: 5
holdout_offset: 2
# The global scan -> pose network, real- and sim-trained.
net_max_range: 20  # m: farther readings are no returns
sim_noise_stddev: 0.03  # m
sim_repeats: 3
sim_jitter_m: 0.1  # m, uniform per axis, repeats after the first
sim_free_poses: 0  # extra training poses over the free cells
sim_clearance_m: 0.3  # m from occupied or unknown cells
# The map-free localizers: responsible networks and the sequence vote.
responsible_train: sim  # off | real | sim
responsible_poses: 30000  # simulated poses over the free cells
responsible_buildings: auto  # all | auto (raw odometry, logs by path) | names
responsible_dropout: 0  # real no-returns are far or glass beams, not random
responsible_ensemble: 3  # members, different seeds and region splits
sequence_max_speed_mps: 1  # m/s
sequence_slack_m: 2  # m
sequence_all_scans: true  # with a raw log: vote over every raw scan
sequence_jump_cost_per_m: ~  # 1.5 with sequence_all_scans (5 scans/s pile up evidence 5x as fast), else 0.5
sequence_memory: 1
sequence_per_member: 24
sequence_regions: 128  # finer regions give finer answers to choose along the sequence
sequence_check: nets  # off | nets (range-profile networks) | map (the bound)
sequence_check_weight: 20  # SequenceVoteOptions 0 (no check there): the check decides
sequence_refine_evaluations: 48
sequence_refine_step_m: 0.25  # m
sequence_refine_step_rad: 0.1  # rad
sequence_carry: ~  # 8 with a sequence_check (refined candidates to carry), else 0
sequence_check_tolerance_m: 0.3  # m
sequence_check_stride: 4  # every 4th beam
sequence_check_positions: 100000  # free positions of the range-profile training
sequence_check_regions: 128
sequence_check_bearings: 72
sequence_check_epochs: 200
sequence_check_hidden: 64
# ReadNetsOptions: wall-aligned features for a partial field of view,
# not standardised (rare edge bins would dominate), mini-batch Adam.
responsible:
  regions: 8
  region_area_m2: 2.5
  method: kmeans
  overlap_m: 0.5
  classifier_hidden: [256]
  classifier_epochs: 100
  classifier_algorithm: adam
  classifier_batch_size: 256
  classifier_adam_learning_rate: 0.003
  tie_margin: 0.3
  max_alternatives: 2
  classifier_features: same
  classifier_fourier_terms: 0
  min_alternative_probability: 0.02
  hidden: [64]
  epochs: 100
  algorithm: adam
  batch_size: 256
  adam_learning_rate: 0.003
  consistency_stddev_m: 0.5
  heading_augment: 0
  features: wall
  fourier_terms: 8
  standardize: false
network:
  hidden: [40]
  hidden_activation: SIGMOID_SYMMETRIC
  output_activation: SIGMOID_SYMMETRIC
  hidden_steepness: 0.5
  output_steepness: 0.5
  init: nguyen-widrow
  algorithm: rprop
  epochs: 250
  batch_size: 0
  adam_learning_rate: 0.001
  keep_best: false
  seed_offset: 0
  threads: ~  # --threads
# The localizers on the raw log. AMCL's values except where a real robot
# and a 5 ms budget need others.
mcl_particles: 5000  # 100 are too few to resolve centimetres
mcl:
  min_particles: 2000  # KLD-sampling shrinks a tracking cloud to this
  max_beams: 60  # nav2's
  sigma_hit: 0.2
  z_hit: 0.95
  z_rand: 0.05
  update_min_d: 0  # m; filter every scan (AMCL's 0.2 m gate only saves CPU)
  update_min_a_deg: 0  # deg; AMCL's 30 only saves CPU
  resample_interval: 1  # nav2's
  kld_bin_xy: 0.5
  motion_alphas: [0.2, 0.2, 0.2, 0.2]  # odometry with a poor heading
  laser_max_range: ~  # m; map_max_range: the map holds only what was seen within it
all_scans: true  # every raw scan (about 0.2 s apart), scored at the paired ones
global_particles: 20000
hybrid_particles: 2000
localizer_network: auto  # auto | global | ensemble (when trained on the raw building)
hybrid_settle_updates: 20  # the network finds the robot, the map keeps it
hybrid_wake_likelihood_ratio: 0.25  # wake for kidnap recovery

quick:
  dataset: mit-csail
  max_scans: 120
  resolution: 0.1
  responsible_poses: 1500
  responsible_ensemble: 1
  sequence_regions: 8
  sequence_check_positions: 3000
  sequence_check_regions: 8
  sequence_check_epochs: 20
  sequence_check_hidden: 16
  responsible:
    regions: 4
    region_area_m2: 8
    classifier_hidden: [32]
    classifier_epochs: 20
    hidden: [16]
    epochs: 20
  network:
    epochs: 40
  global_particles: 5000
