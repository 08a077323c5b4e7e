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
