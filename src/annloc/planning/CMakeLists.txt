annloc_layer(NAME planning
  SRCS astar.cc
  DEPS annloc::world
  TESTS astar_test.cc)
