# libFuzzer targets for every parser (clang, -fsanitize=fuzzer,address,
# undefined). Configured by the `fuzz` preset, which builds only the io
# layer and what it links; see fuzz/README.md.
set(ANNLOC_FUZZ_TARGETS image map_yaml world fann_net fann_data carmen carmen_file dataset
    config model)
# The bag reader (ros/rosbag_io.h) when the ROS 1 packages are there.
if(TARGET annloc_rosbag)
  list(APPEND ANNLOC_FUZZ_TARGETS rosbag)
endif()
foreach(t ${ANNLOC_FUZZ_TARGETS})
  set(srcs fuzz_${t}.cc)
  if(t STREQUAL "config")
    # The config parser alone, not the experiments it configures.
    list(APPEND srcs ${PROJECT_SOURCE_DIR}/src/annloc/experiments/config.cc)
  endif()
  add_executable(fuzz_${t} ${srcs})
  target_include_directories(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${t} PRIVATE annloc::io)
  if(t STREQUAL "rosbag")
    target_link_libraries(fuzz_${t} PRIVATE annloc_rosbag)
  endif()
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(fuzz_all)
foreach(t ${ANNLOC_FUZZ_TARGETS})
  add_dependencies(fuzz_all fuzz_${t})
endforeach()
