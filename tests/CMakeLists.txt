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
