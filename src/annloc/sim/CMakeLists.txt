# Simulation: odometry motion model, robot, controllers, paths, simulator and
# the scan-collection patterns.
annloc_layer(NAME sim
  SRCS motion_model.cc robot_options.cc free_space.cc robot.cc controller.cc
       paths.cc simulator.cc dataset.cc collection.cc crowd.cc multi_simulator.cc scene.cc
       item_moves.cc
  DEPS annloc::sensor
  TESTS motion_model_test.cc free_space_test.cc robot_test.cc
        controller_test.cc simulator_test.cc collection_test.cc
        crowd_test.cc multi_simulator_test.cc scene_test.cc item_moves_test.cc)
