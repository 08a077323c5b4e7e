annloc_layer(NAME common
  SRCS random.cc progress.cc
  DEPS Threads::Threads
  TESTS random_test.cc)
