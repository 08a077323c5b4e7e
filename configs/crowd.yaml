# annloc experiment crowd: its config keys and their values (src/annloc/
# experiments/crowd_experiment.cc documents each key). `--config FILE` and
# `--set key=value` override them; the 'quick' map holds the values of
# --quick runs.

worlds: [rooms, willow]
people: [0, 5, 20, 50]       # crowd sizes
methods: [dr, mcl, hybrid, ann, sequence]
seeds: 10
scans: 60                    # records per run
scan_every: 4                # simulation steps per record
path: loop
person_radius: 0.25          # m
person_speed: 1.0            # m/s
person_clearance: 1.0        # m: no person starts nearer the robot
particles: 3000              # mcl and hybrid
beams: 60                    # likelihood-field beams
beam_skip: true              # AMCL's beam skipping (SensorModelOptions::beam_skip)
tracking_stddev_m: 0.1
tracking_stddev_deg: 5.0
within_scans: 10
training: {poses: 30000, quick: false, occlusion: 0.0}   # the model, on the empty map
two_robots: true             # two robots in the first world, each the other's obstacle

quick:
  worlds: [rooms]
  people: [0, 20]
  seeds: 2
  scans: 30
  particles: 1000
  training: {poses: 1500, quick: true, occlusion: 0.0}
