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

include(cmake/Dependencies.cmake)

add_subdirectory(core)
add_subdirectory(table)
add_subdirectory(plot)
add_subdirectory(geometry)
add_subdirectory(solver)
add_subdirectory(stackup)
add_subdirectory(apps)

if(GEROSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
