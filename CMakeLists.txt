cmake_minimum_required(VERSION 3.25)
project(gerosim VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Gerotor pump simulation from CAD geometry")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GEROSIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GEROSIM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(GEROSIM_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang only; scripts/fuzz.sh)" OFF)

include(GNUInstallDirs)
include(cmake/Dependencies.cmake)

add_subdirectory(core)
add_subdirectory(table)
add_subdirectory(plot)
add_subdirectory(report)
add_subdirectory(geometry)
add_subdirectory(solver)
add_subdirectory(stackup)
add_subdirectory(apps)
option(GEROSIM_BUILD_PYTHON "Build the Python module (pybind11) if pybind11 and Python are found" ON)
if(GEROSIM_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# The installed CMake package: find_package(gerosim) gives gerosim::geometry, gerosim::table,
# gerosim::solver, gerosim::stackup (and gerosim::core, gerosim::plot), static libraries whose
# dependencies the config finds again for the consumer (docs/api.md).
include(CMakePackageConfigHelpers)
set(GEROSIM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/gerosim)
install(EXPORT gerosimTargets NAMESPACE gerosim:: DESTINATION ${GEROSIM_CMAKE_DIR})
configure_package_config_file(cmake/gerosimConfig.cmake.in ${PROJECT_BINARY_DIR}/gerosimConfig.cmake
                              INSTALL_DESTINATION ${GEROSIM_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/gerosimConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/gerosimConfig.cmake ${PROJECT_BINARY_DIR}/gerosimConfigVersion.cmake
        DESTINATION ${GEROSIM_CMAKE_DIR})
install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/gerosim)
# The docs and the bundled pumps go with the binaries: --version names docs/licences.md, and a
# user of an installed gerosim starts from share/gerosim/examples (docs/your-own-pump.md).
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/gerosim FILES_MATCHING PATTERN "*.md" PATTERN "*.toml")
install(DIRECTORY meshes/g78 meshes/step78 DESTINATION ${CMAKE_INSTALL_DATADIR}/gerosim/examples)
install(DIRECTORY examples/python examples/cpp DESTINATION ${CMAKE_INSTALL_DATADIR}/gerosim/examples)

if(GEROSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEROSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GEROSIM_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  add_subdirectory(tests/fuzz)
endif()
