annloc_layer(NAME sensor
  SRCS laser.cc ray_caster.cc
  DEPS annloc::world
  TESTS ray_caster_test.cc laser_test.cc)
