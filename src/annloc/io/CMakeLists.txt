# File formats. The core layers do no I/O; everything that reads or writes a
# file lives here.
set(IO_SRCS
  atomic_file.cc limits.cc output_guard.cc
  # FANN .net / .data (nn engine)
  fann_net_io.cc fann_data_io.cc
  # ROS map_server maps, annloc world files, images
  image.cc map_server.cc world_file.cc
  # CARMEN logs, annloc datasets
  carmen.cc dataset_io.cc
  # experiment outputs: JSON/CSV, gnuplot figures, reports
  report.cc plot.cc)
set(IO_TESTS
  atomic_file_test.cc
  fann_net_io_test.cc fann_data_io_test.cc
  image_test.cc map_server_test.cc world_file_test.cc
  carmen_test.cc dataset_io_test.cc
  report_test.cc plot_test.cc)
set(IO_TEST_DEPS)
if(FANN_FOUND)
  list(APPEND IO_TEST_DEPS PkgConfig::FANN)
endif()
set(IO_DEPS annloc::world annloc::sensor annloc::sim annloc::nn
    yaml-cpp nlohmann_json::nlohmann_json PkgConfig::STB ZLIB::ZLIB)
foreach(layer localization planning)
  if(TARGET annloc::${layer})
    list(APPEND IO_DEPS annloc::${layer})
  endif()
endforeach()
annloc_layer(NAME io
  SRCS ${IO_SRCS}
  DEPS ${IO_DEPS}
  TESTS ${IO_TESTS}
  TEST_DEPS ${IO_TEST_DEPS})
