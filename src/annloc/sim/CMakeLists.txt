annloc_layer(NAME sim
  SRCS motion_model.cc robot_options.cc
  DEPS annloc::sensor
  TESTS motion_model_test.cc)
