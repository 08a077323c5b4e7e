# End-to-end tests of the annloc command-line tool: what a user types.
# Each script takes the annloc binary and a scratch directory.
if(TARGET annloc)
  foreach(t world_cli sim_cli nn_cli localize_cli selection_cli train_cli)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/${t}_test.sh)
      add_test(NAME cli.${t}
        COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/${t}_test.sh
                $<TARGET_FILE:annloc> ${CMAKE_CURRENT_BINARY_DIR}/scratch/${t}
        WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      set_tests_properties(cli.${t} PROPERTIES LABELS cli TIMEOUT 600)
    endif()
  endforeach()
  # `annloc reproduce --quick`: every experiment end to end, report checked.
  # Trains real networks; under the sanitizers it is slow, so the ASan build
  # runs it only when ANNLOC_E2E_UNDER_SANITIZERS is set.
  if(NOT ANNLOC_SANITIZE OR ANNLOC_E2E_UNDER_SANITIZERS)
    add_test(NAME e2e.reproduce_quick
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/reproduce_quick_test.sh
              $<TARGET_FILE:annloc> ${CMAKE_CURRENT_BINARY_DIR}/scratch/reproduce
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(e2e.reproduce_quick PROPERTIES LABELS e2e TIMEOUT 900
                         RUN_SERIAL TRUE)
  endif()
endif()

# `cmake --install` into a scratch prefix, then an outside project built
# against the installed package (tests/install/). Release only: it compiles
# a program of its own.
if(TARGET annloc AND NOT ANNLOC_SANITIZE)
  add_test(NAME install.package
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh
            ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch/install
            ${PROJECT_VERSION} ${CMAKE_CXX_COMPILER}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(install.package PROPERTIES LABELS install TIMEOUT 600)
endif()
# annloc_node on a real ROS 1 master (tests/ros/node_test.sh): bags made by
# `annloc bag from-carmen` from the raw CSAIL log, played at 4x to one node.
# Release only: the node links ROS 1's uninstrumented libraries, and it is
# timed.
if(TARGET annloc AND TARGET annloc_node AND NOT ANNLOC_SANITIZE)
  add_test(NAME ros.node
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros/node_test.sh
            $<TARGET_FILE:annloc> $<TARGET_FILE:annloc_node>
            ${CMAKE_CURRENT_BINARY_DIR}/scratch/ros_node
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(ros.node PROPERTIES LABELS ros TIMEOUT 420 RUN_SERIAL TRUE)
endif()
# `annloc drive` logs with Unix times, a bag made from one, and MRPT's
# carmen2rawlog / rawlog-edit reading one (skipped without mrpt-apps).
if(TARGET annloc AND TARGET annloc_rosbag)
  add_test(NAME ros.carmen_mrpt
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros/carmen_mrpt_test.sh
            $<TARGET_FILE:annloc> ${CMAKE_CURRENT_BINARY_DIR}/scratch/carmen_mrpt
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(ros.carmen_mrpt PROPERTIES LABELS ros TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
# The replay page (view.html) opened in headless Chromium through the
# DevTools protocol; skipped with a message when chromium or node is absent.
if(TARGET annloc)
  add_test(NAME browser.view
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/view_test.sh
            $<TARGET_FILE:annloc> ${CMAKE_CURRENT_BINARY_DIR}/scratch/browser_view
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(browser.view PROPERTIES LABELS browser TIMEOUT 180 SKIP_RETURN_CODE 77)
endif()
# Includes go one way between the layers (the graph in DEVELOPERS.md); the
# second test shows the check rejects a tree with an include the wrong way.
add_test(NAME layers.includes
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layer_includes.sh ${PROJECT_SOURCE_DIR})
add_test(NAME layers.rejects_wrong_way
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layer_includes.sh
          ${CMAKE_CURRENT_SOURCE_DIR}/layers/bad_tree)
set_tests_properties(layers.includes layers.rejects_wrong_way PROPERTIES LABELS layers)
set_tests_properties(layers.rejects_wrong_way PROPERTIES
  PASS_REGULAR_EXPRESSION "grid.h:2: layer 'world' may not include annloc/io/")
# Hostile inputs for every format and command: exit 2, one clear line, no
# output left, no input destroyed, bounded time and memory.
if(TARGET annloc)
  add_test(NAME cli.hostile
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hostile_test.sh
            $<TARGET_FILE:annloc> ${CMAKE_CURRENT_BINARY_DIR}/scratch/hostile
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.hostile PROPERTIES LABELS cli TIMEOUT 900)
endif()
# A generated building annloc was not tuned on: train and replay a
# corrected log of it, localize in it (Release only: it trains networks).
if(TARGET annloc AND NOT ANNLOC_SANITIZE)
  set(heldout_script ${CMAKE_CURRENT_SOURCE_DIR}/cli/heldout_building_test.sh)
  set(heldout_scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch/heldout_building)
  add_test(NAME e2e.heldout_building WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMAND bash ${heldout_script} $<TARGET_FILE:annloc> ${heldout_scratch})
  set_tests_properties(e2e.heldout_building PROPERTIES LABELS e2e TIMEOUT 600)
endif()
# Same seed, same bytes, whatever the thread count (each experiment's
# --quick and `annloc train --quick`, three runs each); crash safety
# (SIGKILL at seeded points, then a rerun; a full disk); sampled valid
# configurations (each experiment's keys within the ranges its config code
# checks, tests/configs/config_probe.cc). Determinism and crash safety run
# long quick runs: Release only. The sampler runs in both builds, fewer
# runs under the sanitizers.
if(TARGET annloc)
  add_executable(config_probe configs/config_probe.cc)
  target_link_libraries(config_probe PRIVATE annloc::experiments)
  if(NOT ANNLOC_SANITIZE)
    add_test(NAME determinism.quick
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/determinism/determinism_test.sh
              $<TARGET_FILE:annloc> ${CMAKE_CURRENT_BINARY_DIR}/scratch/determinism
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(determinism.quick PROPERTIES LABELS e2e TIMEOUT 1200)
    add_test(NAME crash.kill_and_full_disk
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/crash/crash_test.sh
              $<TARGET_FILE:annloc> ${CMAKE_CURRENT_BINARY_DIR}/scratch/crash
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(crash.kill_and_full_disk PROPERTIES LABELS e2e TIMEOUT 600)
    set(sampled_runs 22)  # every experiment twice
    set(sampled_skip "")
  else()
    # Under the sanitizers: six runs of the quicker experiments.
    set(sampled_runs 6)
    set(sampled_skip compare,pathfinding,real)
  endif()
  add_test(NAME configs.sampled
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/configs/sample_configs.py
            $<TARGET_FILE:annloc> $<TARGET_FILE:config_probe>
            ${CMAKE_CURRENT_BINARY_DIR}/scratch/configs --runs ${sampled_runs} --seed 2012
            --skip "${sampled_skip}"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(configs.sampled PROPERTIES LABELS cli TIMEOUT 900)
endif()
# Multi-robot worlds: one log per robot, the view of every agent, bad
# robots, people and items.
if(TARGET annloc)
  add_test(NAME cli.crowd_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/crowd_cli_test.sh
            $<TARGET_FILE:annloc> ${CMAKE_CURRENT_BINARY_DIR}/scratch/crowd_cli
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.crowd_cli PROPERTIES LABELS cli TIMEOUT 600)
endif()
# Long runs in bounded memory: a 4x longer `annloc localize` run peaks
# within a few MB of the short one; killed or out of disk part way, it
# leaves nothing under a final name. Release only (peak RSS under the
# sanitizers measures their shadow memory).
if(TARGET annloc AND NOT ANNLOC_SANITIZE)
  add_test(NAME crash.long_run_memory
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/crash/long_run_test.sh
            $<TARGET_FILE:annloc> ${CMAKE_CURRENT_BINARY_DIR}/scratch/long_run
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(crash.long_run_memory PROPERTIES LABELS cli TIMEOUT 300)
endif()
# The held-out building check's quick subset: one small generated building,
# one laser, quick models; every user command exits 0 with a complete
# metrics.json (Release only: it trains networks).
if(TARGET annloc AND NOT ANNLOC_SANITIZE)
  add_test(NAME e2e.heldout_buildings_quick WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/buildings/heldout_quick_test.sh
      $<TARGET_FILE:annloc> ${CMAKE_CURRENT_BINARY_DIR}/scratch/heldout_buildings_quick)
  set_tests_properties(e2e.heldout_buildings_quick PROPERTIES LABELS e2e TIMEOUT 900)
endif()
