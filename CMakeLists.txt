cmake_minimum_required(VERSION 3.25)
project(annloc VERSION 0.1.0 LANGUAGES CXX)

# annloc: mobile-robot localization with artificial neural networks.
# Layers (linked in one direction, each one CMake target; DEVELOPERS.md):
#   common -> geometry -> world -> sensor -> sim -> localization
#   world -> planning
#   common -> nn
#   {nn, localization, planning} -> learned -> io -> experiments -> apps

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ANNLOC_WERROR "Treat warnings as errors" OFF)
option(ANNLOC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ANNLOC_NATIVE "Optimise for the building machine's CPU (-march=native)" ON)
option(ANNLOC_BUILD_TESTS "Build the unit tests" ON)
option(ANNLOC_BUILD_BENCH "Build the benchmarks (links libfann as the reference)" ON)
option(ANNLOC_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
option(ANNLOC_TSAN "Build with ThreadSanitizer" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(cmake/annloc.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(benchmark)
find_package(OpenMP)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
# Lines and text on figures (io/image.cc).
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-ft freetype2)

if(ANNLOC_BUILD_TESTS OR ANNLOC_BUILD_BENCH)
  pkg_check_modules(FANN IMPORTED_TARGET fann)
  find_library(ANNLOC_DOUBLEFANN_LIB doublefann)
endif()

if(ANNLOC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Layers in dependency order; a layer's folder holds its CMakeLists.txt.
foreach(layer common geometry world sensor sim nn localization planning learned
        io experiments)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/annloc/${layer}/CMakeLists.txt)
    add_subdirectory(src/annloc/${layer})
  endif()
endforeach()
# ROS 1: the bag I/O of `annloc bag` and the node annloc_node (ros/).
if(EXISTS ${PROJECT_SOURCE_DIR}/ros/CMakeLists.txt)
  add_subdirectory(ros)
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/apps/CMakeLists.txt)
  add_subdirectory(apps)
endif()
if(ANNLOC_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(ANNLOC_FUZZ)
  add_subdirectory(fuzz)
endif()
if(ANNLOC_BUILD_TESTS AND EXISTS ${PROJECT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()

# Install rules and the CMake package (find_package(annloc)); see the file.
include(cmake/annloc_install.cmake)
