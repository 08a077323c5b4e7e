# Install rules: `cmake --install build/release [--prefix DIR]` installs
#   bin/annloc                               the command-line tool
#   include/annloc/<layer>/*.h               the library headers (+ version.h)
#   lib/libannloc_<layer>.a                  one static library per layer
#   lib/cmake/annloc/                        the CMake package (find_package(annloc))
#   share/annloc/{worlds,data}/              the built-in worlds and the shipped logs
#   share/annloc/configs/                    the experiments' shipped configs
# Every library declared with annloc_layer() is exported as annloc::<layer>;
# a new layer needs no change here. A new public dependency of a layer needs
# its find_dependency() line in cmake/annlocConfig.cmake.in.

include(CMakePackageConfigHelpers)

set(ANNLOC_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/annloc)
set(ANNLOC_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/annloc)

if(TARGET annloc)
  install(TARGETS annloc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(TARGETS annloc_flags EXPORT annlocTargets)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/annloc/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/annloc
        FILES_MATCHING PATTERN "*.h"
        PATTERN "*test*.h" EXCLUDE
        PATTERN "testdata" EXCLUDE)
install(FILES ${PROJECT_BINARY_DIR}/generated/annloc/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/annloc)

# The built-in worlds, the shipped data and the experiments' configs; the
# installed tool finds them from its own location (bin/../share/annloc).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/worlds/
        DESTINATION ${ANNLOC_INSTALL_DATADIR}/worlds
        PATTERN "*.py" EXCLUDE)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/
        DESTINATION ${ANNLOC_INSTALL_DATADIR}/data)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/
        DESTINATION ${ANNLOC_INSTALL_DATADIR}/configs)

install(EXPORT annlocTargets NAMESPACE annloc::
        DESTINATION ${ANNLOC_INSTALL_CMAKEDIR})

get_property(ANNLOC_EXPORTED_LAYERS GLOBAL PROPERTY ANNLOC_LAYERS)
configure_package_config_file(
    ${PROJECT_SOURCE_DIR}/cmake/annlocConfig.cmake.in
    ${PROJECT_BINARY_DIR}/annlocConfig.cmake
    INSTALL_DESTINATION ${ANNLOC_INSTALL_CMAKEDIR}
    PATH_VARS ANNLOC_INSTALL_DATADIR)
write_basic_package_version_file(
    ${PROJECT_BINARY_DIR}/annlocConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/annlocConfig.cmake
              ${PROJECT_BINARY_DIR}/annlocConfigVersion.cmake
        DESTINATION ${ANNLOC_INSTALL_CMAKEDIR})
