# The thesis' experiments and the comparisons: drivers over the library
# layers, plus the shared machinery: registry, config reading, reports.
annloc_layer(NAME experiments
  SRCS experiment.cc config.cc reproduce.cc all_experiments.cc learned_config.cc
       network_report.cc live_run.cc rotation_experiment.cc line_experiment.cc
       selection_run.cc selection_experiment.cc grid_experiment.cc adapt_experiment.cc
       kidnap_experiment.cc real_experiment.cc landmarks_experiment.cc spiral_experiment.cc
       pathfinding_experiment.cc localize_run.cc compare_experiment.cc run_pages.cc
       crowd_experiment.cc
  DEPS annloc::io yaml-cpp nlohmann_json::nlohmann_json
  TESTS config_test.cc experiment_test.cc learned_config_test.cc network_report_test.cc
        live_run_test.cc rotation_experiment_test.cc line_experiment_test.cc
        selection_run_test.cc selection_experiment_test.cc grid_experiment_test.cc
        real_experiment_test.cc landmarks_experiment_test.cc
        localize_run_test.cc compare_experiment_test.cc
        shipped_configs_test.cc run_pages_test.cc crowd_experiment_test.cc)
