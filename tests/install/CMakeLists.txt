# A project outside annloc's tree that uses the installed package, as another
# C++ project would: find_package(annloc) and link the namespaced targets.
cmake_minimum_required(VERSION 3.25)
project(annloc_install_probe LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(annloc REQUIRED)

add_executable(annloc_install_probe main.cc)
target_link_libraries(annloc_install_probe PRIVATE annloc::io annloc::nn annloc::sensor)
target_compile_definitions(annloc_install_probe PRIVATE
    PROBE_PACKAGE_VERSION="${annloc_VERSION}"
    PROBE_WORLDS_DIR="${annloc_WORLDS_DIR}")
install(TARGETS annloc_install_probe RUNTIME DESTINATION bin)
