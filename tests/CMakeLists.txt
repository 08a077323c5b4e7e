# End-to-end tests of the annloc command-line tool: what a user types.
# Each script takes the annloc binary and a scratch directory.
if(TARGET annloc)
  foreach(t world_cli sim_cli nn_cli localize_cli selection_cli)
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
# Hostile inputs for every format and command: exit 2, one clear line, no
# output left, no input destroyed, bounded time and memory.
if(TARGET annloc)
  add_test(NAME cli.hostile
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hostile_test.sh
            $<TARGET_FILE:annloc> ${CMAKE_CURRENT_BINARY_DIR}/scratch/hostile
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.hostile PROPERTIES LABELS cli TIMEOUT 900)
endif()
