# The annloc command-line tool. Each *_commands.cc registers one group of
# subcommands; the library layers do the work.
add_executable(annloc
  annloc/main.cc
  annloc/world_commands.cc
  annloc/sim_commands.cc
  annloc/scene_drive.cc
  annloc/nn_commands.cc
  annloc/localize_commands.cc
  annloc/map_commands.cc
  annloc/experiment_commands.cc
  annloc/bag_commands.cc
  annloc/view_commands.cc
  annloc/train_commands.cc
  annloc/cli_checks.cc)
target_include_directories(annloc PRIVATE ${PROJECT_SOURCE_DIR})
set(ANNLOC_APP_LIBS annloc::common annloc::geometry annloc::world annloc::sensor)
foreach(layer sim nn localization planning learned io experiments)
  if(TARGET annloc::${layer})
    list(APPEND ANNLOC_APP_LIBS annloc::${layer})
  endif()
endforeach()
target_link_libraries(annloc PRIVATE ${ANNLOC_APP_LIBS} CLI11::CLI11)
target_link_libraries(annloc PRIVATE annloc_rosbag_loader)
add_dependencies(annloc annloc_rosbag_module)
