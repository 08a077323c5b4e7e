# File formats. The core layers do no I/O; everything that reads or writes a
# file lives here.
set(IO_SRCS
  atomic_file.cc limits.cc output_guard.cc
  # FANN .net / .data (nn engine)
  fann_net_io.cc fann_data_io.cc
  # ROS map_server maps, annloc world files, images
  image.cc cairo_loader.cc map_server.cc world_file.cc world_entities.cc
  # CARMEN logs, annloc datasets, scans at known poses
  carmen.cc dataset_io.cc posed_scans.cc csail_pairing.cc datasets.cc building_logs.cc
  # the learned localizers' files
  learned_io.cc model_io.cc
  # experiment outputs: JSON/CSV, gnuplot figures, reports
  report.cc plot.cc
  # the replay page of a run (run_view.html.in embedded at build time)
  run_view.cc)
set(IO_TESTS
  atomic_file_test.cc
  fann_net_io_test.cc fann_data_io_test.cc
  image_test.cc map_server_test.cc world_file_test.cc world_entities_test.cc
  carmen_test.cc dataset_io_test.cc csail_pairing_test.cc building_logs_test.cc
  report_test.cc plot_test.cc run_view_test.cc model_io_test.cc)
set(IO_TEST_DEPS)
if(FANN_FOUND)
  list(APPEND IO_TEST_DEPS PkgConfig::FANN)
endif()
set(IO_DEPS annloc::world annloc::sensor annloc::sim annloc::nn annloc::learned
    yaml-cpp nlohmann_json::nlohmann_json PkgConfig::STB ZLIB::ZLIB ${CMAKE_DL_LIBS})
annloc_layer(NAME io
  SRCS ${IO_SRCS}
  DEPS ${IO_DEPS}
  TESTS ${IO_TESTS}
  TEST_DEPS ${IO_TEST_DEPS})
# Cairo's headers only: its functions are loaded on first use (cairo_loader.cc).
target_include_directories(annloc_io SYSTEM PRIVATE ${CAIRO_INCLUDE_DIRS})

# Figure labels are drawn in DejaVu Sans, loaded from this file at run time.
find_file(ANNLOC_LABEL_FONT DejaVuSans.ttf
  PATHS /usr/share/fonts/truetype/dejavu /usr/share/fonts/dejavu /usr/share/fonts/TTF
  NO_DEFAULT_PATH)
if(NOT ANNLOC_LABEL_FONT)
  message(FATAL_ERROR "DejaVuSans.ttf not found (Debian: fonts-dejavu-core; or set ANNLOC_LABEL_FONT)")
endif()
set_property(SOURCE image.cc APPEND PROPERTY COMPILE_DEFINITIONS
             "ANNLOC_LABEL_FONT=\"${ANNLOC_LABEL_FONT}\"")

# The replay page's source stays a readable HTML file; it is compiled in as a
# raw string literal (regenerated when the file changes).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/run_view.html.in)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/run_view.html.in ANNLOC_RUN_VIEW_PAGE)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/run_view_page.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/annloc/io/run_view_page.h @ONLY)
target_include_directories(annloc_io PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# The model test checks every network file of a model with libfann.
if(TARGET io_test AND FANN_FOUND)
  target_compile_definitions(io_test PRIVATE ANNLOC_HAVE_FANN=1)
endif()
