annloc_layer(NAME geometry
  SRCS pose2d.cc polygon.cc
  DEPS annloc::common Eigen3::Eigen
  TESTS pose2d_test.cc polygon_test.cc)
