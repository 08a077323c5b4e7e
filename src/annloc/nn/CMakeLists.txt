annloc_layer(NAME nn
  SRCS network.cc
  DEPS annloc::common Eigen3::Eigen)
