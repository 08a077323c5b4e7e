# The thesis' experiments and the comparisons, as library code, plus the
# shared machinery: registry, config reading, metrics, the reproduce report.
annloc_layer(NAME experiments
  SRCS experiment.cc config.cc metrics.cc reproduce.cc all_experiments.cc
       scan_net.cc live_run.cc rotation_experiment.cc line_experiment.cc
       selection.cc selection_experiment.cc
       responsible_nets.cc range_profile_nets.cc sequence_vote.cc grid_experiment.cc adapt_experiment.cc kidnap_experiment.cc
       known_pose_mapper.cc real_experiment.cc
       room_classifier.cc steering_net.cc landmarks_experiment.cc spiral_experiment.cc
       pathfinding_experiment.cc
       localize_run.cc compare_experiment.cc
       localization_model.cc ../io/model_io.cc
  DEPS annloc::io yaml-cpp nlohmann_json::nlohmann_json
  TESTS config_test.cc metrics_test.cc experiment_test.cc range_profile_nets_test.cc
        scan_net_test.cc live_run_test.cc rotation_experiment_test.cc line_experiment_test.cc
        selection_test.cc selection_experiment_test.cc
        responsible_nets_test.cc sequence_vote_test.cc grid_experiment_test.cc
        known_pose_mapper_test.cc real_experiment_test.cc
        room_classifier_test.cc steering_net_test.cc landmarks_experiment_test.cc
        localize_run_test.cc compare_experiment_test.cc localization_model_test.cc)
# The in-memory model records the version that trained it.
set_source_files_properties(localization_model.cc PROPERTIES
  COMPILE_DEFINITIONS ANNLOC_VERSION="${PROJECT_VERSION}")
# The model test checks every network file of a model with libfann.
if(TARGET experiments_test AND FANN_FOUND)
  target_link_libraries(experiments_test PRIVATE PkgConfig::FANN)
  target_compile_definitions(experiments_test PRIVATE ANNLOC_HAVE_FANN=1)
endif()
