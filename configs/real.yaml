# annloc experiment real: its config keys and their values (src/annloc/
# experiments/real_experiment.cc documents each key). `--config FILE` and
# `--set key=value` override them; the 'quick' map holds the values of
# --quick runs. Keys not listed here take a value derived from others:
# sequence_jump_cost_per_m (1.5 with sequence_all_scans, else 0.5),
# sequence_carry (8 with a sequence_check, else 0), mcl.laser_max_range
# (map_max_range); the 'responsible' section (ReadNetsOptions: regions 8,
# wall-aligned features, mini-batch Adam).

# Buildings: shipped names (all, intel-lab, aces, mit-csail) or corrected
# CARMEN logs, comma-separated; a raw log and its pairing for a single log.
datasets_dir: ""
dataset: all
raw_log: ""
pairing: ""
max_scans: 0                 # scans read per log (0: all)
# The map at the reference poses.
resolution: 0.05             # m per cell
map_max_range: 20.0          # m
# Held-out trajectory segments.
segments: 10
holdout_every: 5
holdout_offset: 2
# The global scan -> pose network, real- and sim-trained.
net_max_range: 20.0          # m
network: {hidden: [40], epochs: 250}
sim_noise_stddev: 0.03       # m
sim_repeats: 3
sim_jitter_m: 0.1            # m
sim_free_poses: 0
sim_clearance_m: 0.3         # m
# The responsible networks (the map-free ANN) and the sequence vote.
responsible_train: sim       # off | real | sim
responsible_poses: 30000
responsible_buildings: auto  # all | auto | names or logs, comma-separated
responsible_dropout: 0.0
responsible_ensemble: 3
sequence_max_speed_mps: 1.0  # m/s
sequence_slack_m: 2.0        # m
sequence_all_scans: true
sequence_memory: 1.0
sequence_per_member: 24
sequence_regions: 128
sequence_check: nets         # off | nets | map
sequence_check_weight: 20.0
sequence_refine_evaluations: 48
sequence_refine_step_m: 0.25     # m
sequence_refine_step_rad: 0.1    # rad
sequence_check_tolerance_m: 0.3  # m
sequence_check_stride: 4
sequence_check_positions: 100000
sequence_check_regions: 128
sequence_check_bearings: 72
sequence_check_epochs: 200
sequence_check_hidden: 64
# The localizers on the raw log (MCL, EKF, hybrid).
mcl_particles: 5000
mcl:
  min_particles: 2000
  max_beams: 60
  update_min_d: 0.0          # m
  update_min_a_deg: 0.0      # deg
  resample_interval: 1
  motion_alphas: [0.2, 0.2, 0.2, 0.2]
all_scans: true
global_particles: 20000
hybrid_particles: 2000
localizer_network: auto      # auto | global | ensemble
hybrid_settle_updates: 20
hybrid_wake_likelihood_ratio: 0.25

quick:
  dataset: mit-csail
  max_scans: 120
  resolution: 0.1
  network: {epochs: 40}
  responsible_poses: 1500
  responsible_ensemble: 1
  sequence_regions: 8
  sequence_check_positions: 3000
  sequence_check_regions: 8
  sequence_check_epochs: 20
  sequence_check_hidden: 16
  global_particles: 5000
