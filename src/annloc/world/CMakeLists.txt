annloc_layer(NAME world
  SRCS occupancy_grid.cc world.cc distance_map.cc
  DEPS annloc::geometry
  TESTS occupancy_grid_test.cc world_test.cc distance_map_test.cc)
