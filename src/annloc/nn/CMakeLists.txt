# The MLP engine: FANN 2.2-compatible numerics on Eigen kernels.
set(NN_TEST_DEPS)
if(FANN_FOUND)
  list(APPEND NN_TEST_DEPS PkgConfig::FANN)
endif()
# FANN-exact mode must round like libfann (built for baseline x86-64, no FMA):
# no contraction of a*b+c into fused multiply-adds in the scalar code.
# Eigen's kernels use explicit FMA intrinsics and are unaffected.
set_source_files_properties(activation.cc trainer.cc fixed_point.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# sqrt without errno (the trainers never take the root of a negative): lets
# GCC vectorise Adam's per-weight update, bit for bit the same values.
set_property(SOURCE trainer.cc APPEND PROPERTY COMPILE_OPTIONS -fno-math-errno)
# GCC 12 also reports the GCC bug 105593 false positive as a definite
# -Wuninitialized inside avx512fintrin.h for Eigen's double-precision AVX-512
# kernels; only in the files that instantiate them.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  set_property(SOURCE network.cc trainer.cc cascade.cc APPEND PROPERTY COMPILE_OPTIONS -Wno-uninitialized)
endif()
annloc_layer(NAME nn
  SRCS activation.cc train_data.cc network.cc trainer.cc fixed_point.cc cascade.cc
  DEPS annloc::common Eigen3::Eigen Threads::Threads
  TESTS activation_test.cc network_test.cc trainer_test.cc fann_agreement_test.cc cascade_test.cc
  TEST_DEPS ${NN_TEST_DEPS})
if(TARGET nn_test AND FANN_FOUND)
  target_compile_definitions(nn_test PRIVATE ANNLOC_HAVE_FANN=1)
endif()
# Agreement with libdoublefann and libfixedfann (FANN's double and fixed-point
# builds) needs one binary each: they export the same symbols as libfann.
# They also read and write .net files through annloc::io (test only; the
# library does not depend on io).
if(ANNLOC_BUILD_TESTS)
  find_library(ANNLOC_FIXEDFANN_LIB fixedfann)
endif()
foreach(peer doublefann fixedfann)
  string(TOUPPER ${peer} PEER)
  if(ANNLOC_BUILD_TESTS AND ANNLOC_${PEER}_LIB)
    add_executable(nn_${peer}_test ${peer}_agreement_test.cc)
    target_link_libraries(nn_${peer}_test PRIVATE annloc_nn annloc::io
                          ${ANNLOC_${PEER}_LIB} GTest::gtest_main)
    gtest_discover_tests(nn_${peer}_test
        WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
        DISCOVERY_MODE PRE_TEST
        PROPERTIES LABELS nn)
  endif()
endforeach()
# GCC 12 reports false 'maybe-uninitialized' warnings inside its own
# avx512fintrin.h when Eigen's AVX-512 kernels are inlined (GCC bug 105593);
# they would break -Werror builds of every target that instantiates them.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(annloc_nn PUBLIC -Wno-maybe-uninitialized)
  if(ANNLOC_SANITIZE)  # same false positive, reported as definite under ASan
    target_compile_options(annloc_nn PUBLIC -Wno-uninitialized)
  endif()
endif()
