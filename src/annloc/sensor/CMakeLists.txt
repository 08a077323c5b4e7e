annloc_layer(NAME sensor
  SRCS laser.cc ray_caster.cc discs.cc
  DEPS annloc::world
  TESTS ray_caster_test.cc laser_test.cc discs_test.cc)
