# Shared compile flags and annloc_layer(), which declares one library per layer.

include(GNUInstallDirs)

set(ANNLOC_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wcast-align -Woverloaded-virtual -Wformat=2 -Wimplicit-fallthrough)
if(ANNLOC_WERROR)
  list(APPEND ANNLOC_WARNINGS -Werror)
endif()
# GCC 12 false positives that would break -Werror builds:
# - -Wrestrict inside std::string concatenation at -O3 (GCC bug 105329);
# - -Wmaybe-uninitialized inside avx512fintrin.h when Eigen's AVX-512 kernels
#   are inlined (GCC bug 105593); under ASan it is reported as -Wuninitialized.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND
   CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND ANNLOC_WARNINGS -Wno-restrict -Wno-maybe-uninitialized)
  if(ANNLOC_SANITIZE)
    list(APPEND ANNLOC_WARNINGS -Wno-uninitialized)
  endif()
endif()

# annloc_flags reaches every layer (exported as annloc::flags). The warnings
# and the source/generated include paths apply to annloc's own build only; an
# installed package's users get the installed include folder. -march=native
# is passed on to them: Eigen's alignment depends on the vector ISA, so a
# user's code must be compiled for the same CPU features as the libraries.
add_library(annloc_flags INTERFACE)
set_target_properties(annloc_flags PROPERTIES EXPORT_NAME flags)
target_compile_options(annloc_flags INTERFACE $<BUILD_INTERFACE:${ANNLOC_WARNINGS}>)
target_include_directories(annloc_flags INTERFACE
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
if(ANNLOC_NATIVE)
  target_compile_options(annloc_flags INTERFACE -march=native)
endif()
if(ANNLOC_SANITIZE)
  target_compile_options(annloc_flags INTERFACE
      -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(annloc_flags INTERFACE -fsanitize=address,undefined)
endif()
if(ANNLOC_FUZZ)
  # Coverage instrumentation for the libraries; the fuzz targets link the
  # fuzzer runtime (fuzz/CMakeLists.txt).
  target_compile_options(annloc_flags INTERFACE
      -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  target_link_options(annloc_flags INTERFACE -fsanitize=address,undefined)
endif()
if(ANNLOC_TSAN)
  target_compile_options(annloc_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(annloc_flags INTERFACE -fsanitize=thread)
endif()
# The source directory reaches only the files that include it (not every
# compile line), so object files do not depend on where the tree is checked out.
configure_file(${PROJECT_SOURCE_DIR}/cmake/source_dir.h.in
               ${PROJECT_BINARY_DIR}/generated/annloc/source_dir.h @ONLY)
# annloc/version.h (ANNLOC_VERSION), installed with the headers.
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.h.in
               ${PROJECT_BINARY_DIR}/generated/annloc/version.h @ONLY)
target_include_directories(annloc_flags INTERFACE
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)

# annloc_layer(NAME name SRCS ... DEPS ... [TESTS ...] [TEST_DEPS ...])
# Declares the static library annloc_<name> (alias annloc::<name>, the same
# name in the installed package) and, when tests are on, one GoogleTest binary
# <name>_test built from TESTS. The library joins the export set annlocTargets
# and the global property ANNLOC_LAYERS (cmake/annloc_install.cmake).
function(annloc_layer)
  cmake_parse_arguments(L "" "NAME" "SRCS;DEPS;TESTS;TEST_DEPS" ${ARGN})
  set(target annloc_${L_NAME})
  add_library(${target} STATIC ${L_SRCS})
  add_library(annloc::${L_NAME} ALIAS ${target})
  target_link_libraries(${target} PUBLIC annloc_flags ${L_DEPS})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON
                        EXPORT_NAME ${L_NAME})
  set_property(GLOBAL APPEND PROPERTY ANNLOC_LAYERS ${L_NAME})
  install(TARGETS ${target} EXPORT annlocTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  if(ANNLOC_BUILD_TESTS AND L_TESTS)
    add_executable(${L_NAME}_test ${L_TESTS})
    target_link_libraries(${L_NAME}_test PRIVATE ${target} ${L_TEST_DEPS}
                          GTest::gmock GTest::gtest_main)
    gtest_discover_tests(${L_NAME}_test
        WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
        DISCOVERY_MODE PRE_TEST
        PROPERTIES LABELS ${L_NAME})
  endif()
endfunction()
