annloc_layer(NAME common
  SRCS random.cc progress.cc parallel.cc
  DEPS Threads::Threads
  TESTS random_test.cc parallel_test.cc)
