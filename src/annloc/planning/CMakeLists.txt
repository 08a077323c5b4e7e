annloc_layer(NAME planning
  SRCS astar.cc
  DEPS annloc::localization
  TESTS astar_test.cc)
