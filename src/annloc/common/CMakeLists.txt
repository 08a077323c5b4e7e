annloc_layer(NAME common
  SRCS random.cc progress.cc parallel.cc log.cc
  DEPS Threads::Threads
  TESTS random_test.cc parallel_test.cc log_test.cc hash_test.cc)
