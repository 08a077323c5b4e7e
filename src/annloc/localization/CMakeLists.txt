annloc_layer(NAME localization
  SRCS localizer.cc sensor_model.cc particle_filter.cc mcl.cc markov.cc ekf.cc
       dead_reckoning.cc hybrid.cc factory.cc scan_matcher.cc
  DEPS annloc::sim
  TESTS localizer_test.cc sensor_model_test.cc particle_filter_test.cc
        mcl_test.cc markov_test.cc ekf_test.cc hybrid_test.cc scan_matcher_test.cc)
# GCC 12 reports false 'maybe-uninitialized' warnings inside its own
# avx512fintrin.h when Eigen's AVX-512 kernels are inlined (GCC bug 105593),
# seen in the sanitizer build; as in src/annloc/nn. PUBLIC: planning and the
# tests include the same Eigen code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(annloc_localization PUBLIC -Wno-maybe-uninitialized)
endif()
