# annloc_node parameters for the MIT CSAIL log (data/mit-csail), the filter
# settings of `annloc experiment real` on that robot. Load with
#   <rosparam file="$(find ...)/csail.yaml" command="load" ns="annloc_node"/>
# or the launch file ros/launch/annloc.launch. Names and meanings: docs/ros.md.
method: hybrid            # hybrid | mcl | ann | sequence
model: ""                 # a model directory (`annloc train`); "": networks trained at start-up
allow_other_map: false    # run a model trained on another map
min_particles: 2000       # KLD-sampling keeps at least this many
max_particles: 5000
global_particles: 100000  # spread by global_localization (the whole CSAIL floor)
kld_err: 0.01
kld_z: 0.99
update_min_d: 0.0         # filter every scan
update_min_a: 0.0
resample_interval: 1
recovery_alpha_slow: 0.001  # amcl's recovery (kidnapping)
recovery_alpha_fast: 0.1
laser_max_beams: 60
laser_z_hit: 0.95
laser_z_rand: 0.05
laser_sigma_hit: 0.2
laser_likelihood_max_dist: 2.0
laser_max_range: 20.0     # the map holds walls seen within 20 m
laser_min_range: -1.0     # -1: the scan's range_min
odom_model_type: diff-corrected
odom_alpha1: 0.2
odom_alpha2: 0.2
odom_alpha3: 0.2
odom_alpha4: 0.2
global_frame_id: map
odom_frame_id: odom
base_frame_id: base_link
transform_tolerance: 0.1
seed: 1
