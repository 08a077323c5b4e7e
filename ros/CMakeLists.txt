# annloc on ROS 1 (Debian 12's ros-core, roscpp 1.15): the bag reader/writer
# used by `annloc bag` and the localization node `annloc_node`.
#
# ROS 1's generated message headers use std::allocator<void>::rebind, removed
# in C++20, so every translation unit that includes a ROS header is compiled
# as C++17 and talks to annloc (C++20) only through a header of plain
# standard types (rosbag_io.h, node_core.h). The core layers never see ROS.
#
# Debian's catkin CMake configs need its python3 modules (and catkin itself
# for tf2_ros), so the ROS libraries are found through pkg-config; rosbag's
# .pc names a pluginlib.pc that Debian does not ship, so it is assembled here.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ROS1 REQUIRED IMPORTED_TARGET
  roscpp rosconsole tf2_ros tf2 sensor_msgs nav_msgs geometry_msgs std_srvs tf2_msgs
  diagnostic_updater diagnostic_msgs std_msgs)
find_library(ANNLOC_ROSBAG_LIB rosbag REQUIRED)
find_library(ANNLOC_ROSBAG_STORAGE_LIB rosbag_storage REQUIRED)
find_library(ANNLOC_CONSOLE_BRIDGE_LIB console_bridge REQUIRED)
find_library(ANNLOC_CLASS_LOADER_LIB class_loader REQUIRED)
find_library(ANNLOC_ROSLZ4_LIB roslz4 REQUIRED)
add_library(annloc_ros1_rosbag INTERFACE)
target_include_directories(annloc_ros1_rosbag SYSTEM INTERFACE
  /usr/include/pluginlib /usr/include/class_loader /usr/include/rcpputils
  /usr/include/rcutils /usr/include/ament_index_cpp)
target_link_libraries(annloc_ros1_rosbag INTERFACE
  ${ANNLOC_ROSBAG_LIB} ${ANNLOC_ROSBAG_STORAGE_LIB} ${ANNLOC_ROSLZ4_LIB}
  ${ANNLOC_CONSOLE_BRIDGE_LIB} ${ANNLOC_CLASS_LOADER_LIB} PkgConfig::ROS1)

# Bags <-> plain structs (C++17).
add_library(annloc_rosbag STATIC rosbag_io.cc)
target_link_libraries(annloc_rosbag PUBLIC annloc_flags PRIVATE annloc_ros1_rosbag)
target_include_directories(annloc_rosbag PUBLIC ${PROJECT_SOURCE_DIR})
set_target_properties(annloc_rosbag PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)

# The same functions as the module libannloc_rosbag.so (rosbag_module.h),
# beside the annloc tool, which loads it on its first bag operation instead
# of linking the ROS libraries (most of its start-up time otherwise), and
# the tool's side of it (annloc_rosbag_loader, no ROS).
include(GNUInstallDirs)
add_library(annloc_rosbag_module MODULE rosbag_io.cc rosbag_module.cc)
target_link_libraries(annloc_rosbag_module PRIVATE annloc_flags annloc_ros1_rosbag)
target_include_directories(annloc_rosbag_module PRIVATE ${PROJECT_SOURCE_DIR})
target_link_options(annloc_rosbag_module PRIVATE -Wl,-Bsymbolic -Wl,--no-undefined)
set_target_properties(annloc_rosbag_module PROPERTIES CXX_STANDARD 17 OUTPUT_NAME annloc_rosbag
  PREFIX lib CXX_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/apps)
add_library(annloc_rosbag_loader STATIC rosbag_loader.cc)
target_link_libraries(annloc_rosbag_loader PUBLIC annloc_flags ${CMAKE_DL_LIBS})
target_include_directories(annloc_rosbag_loader PUBLIC ${PROJECT_SOURCE_DIR})
file(RELATIVE_PATH ANNLOC_ROSBAG_MODULE_DIR ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/annloc)
target_compile_definitions(annloc_rosbag_loader PRIVATE
  ANNLOC_ROSBAG_MODULE_DIR="${ANNLOC_ROSBAG_MODULE_DIR}")
install(TARGETS annloc_rosbag_module LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/annloc)

# The localizer behind the node (C++20, no ROS).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_core.cc)
  add_library(annloc_node_core STATIC node_core.cc)
  target_link_libraries(annloc_node_core PUBLIC annloc_flags
    PRIVATE annloc::localization annloc::io annloc::experiments)
  target_include_directories(annloc_node_core PUBLIC ${PROJECT_SOURCE_DIR})

  # The node (C++17, ROS).
  add_executable(annloc_node annloc_node.cc)
  target_link_libraries(annloc_node PRIVATE annloc_node_core annloc_flags PkgConfig::ROS1)
  set_target_properties(annloc_node PROPERTIES CXX_STANDARD 17)
endif()

# The build folder as the ROS package 'annloc' (package.xml, launch file,
# parameters beside the node), for roslaunch / rosrun.
configure_file(package.xml.in ${CMAKE_CURRENT_BINARY_DIR}/package.xml @ONLY)
configure_file(launch/annloc.launch ${CMAKE_CURRENT_BINARY_DIR}/launch/annloc.launch COPYONLY)
configure_file(config/csail.yaml ${CMAKE_CURRENT_BINARY_DIR}/config/csail.yaml COPYONLY)

# The node's localizer on the shipped CSAIL data, without ROS (Release only:
# 100000-particle global starts on three seeds). One process for all its
# cases: they share the map and the model it trains.
if(ANNLOC_BUILD_TESTS AND TARGET annloc_node_core AND NOT ANNLOC_SANITIZE)
  add_executable(ros_node_core_test ${PROJECT_SOURCE_DIR}/tests/ros/node_core_test.cc)
  target_link_libraries(ros_node_core_test PRIVATE annloc_node_core annloc::experiments annloc::io
                        GTest::gtest_main)
  add_test(NAME ros.node_core COMMAND ros_node_core_test WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(ros.node_core PROPERTIES LABELS ros TIMEOUT 300)
endif()
