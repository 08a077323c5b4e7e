# Benchmarks: `make bench` runs every program listed in bench/run.sh.
# Each bench program is optional while it is being written.
foreach(b nn_vs_fann raycast_bench sim_bench localization_bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${b}.cc)
    add_executable(${b} ${b}.cc)
    target_include_directories(${b} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${b} PRIVATE annloc::io benchmark::benchmark)
  endif()
endforeach()
if(TARGET nn_vs_fann AND FANN_FOUND)
  target_link_libraries(nn_vs_fann PRIVATE PkgConfig::FANN)
endif()
