# Every dependency comes from a Debian 12 package; a missing one stops the configure step
# and names the package to install (scripts/install-deps.sh installs them all).

macro(gerosim_require name debian_package)
  find_package(${name} ${ARGN} QUIET)
  if(NOT ${name}_FOUND)
    message(FATAL_ERROR "gerosim needs ${name}: install the Debian package '${debian_package}' "
                        "(apt-get install ${debian_package}, or run scripts/install-deps.sh)")
  endif()
endmacro()

gerosim_require(Threads "libc6-dev")
gerosim_require(Boost "libboost-dev" 1.74)
gerosim_require(CGAL "libcgal-dev")
gerosim_require(Eigen3 "libeigen3-dev" NO_MODULE)
gerosim_require(fmt "libfmt-dev")
gerosim_require(nlohmann_json "nlohmann-json3-dev")
gerosim_require(CLI11 "libcli11-dev")
gerosim_require(tomlplusplus "libtomlplusplus-dev")
gerosim_require(OpenSSL "libssl-dev")
gerosim_require(SUNDIALS "libsundials-dev" 6)
gerosim_require(SQLite3 "libsqlite3-dev")
gerosim_require(ZLIB "zlib1g-dev")
# NLopt's C library; nlopt.hpp (libnlopt-cxx-dev) is an inline C++ wrapper over it.
gerosim_require(NLopt "libnlopt-dev")

# MPI is optional: gerosim-stackup then shares a study's samples between the ranks of mpirun.
option(GEROSIM_WITH_MPI "Build MPI support into gerosim-stackup if MPI is found" ON)
if(GEROSIM_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    message(STATUS "gerosim-stackup: MPI support on (${MPI_CXX_LIBRARY_VERSION_STRING})")
  else()
    message(STATUS "gerosim-stackup: MPI not found (Debian: libopenmpi-dev openmpi-bin): threads only")
  endif()
endif()

# STEP (OpenCASCADE) is optional: without it, .step/.stp files are refused with a clear message.
# The libraries are found one by one: Debian's OpenCASCADEConfig.cmake insists on the
# visualisation and OCAF libraries, which reading STEP does not need.
option(GEROSIM_WITH_STEP "Read STEP files through OpenCASCADE if it is found" ON)
set(GEROSIM_STEP_FOUND OFF)
if(GEROSIM_WITH_STEP)
  find_path(OpenCASCADE_INCLUDE_DIR NAMES STEPControl_Reader.hxx PATH_SUFFIXES opencascade)
  set(GEROSIM_OCCT_LIBRARIES)
  set(GEROSIM_STEP_FOUND ${OpenCASCADE_INCLUDE_DIR})
  foreach(lib TKSTEP TKSTEPBase TKSTEPAttr TKSTEP209 TKXSBase TKBO TKBool TKTopAlgo TKPrim TKGeomAlgo TKShHealing
              TKBRep TKGeomBase TKG3d TKG2d TKMath TKernel)
    find_library(GEROSIM_OCCT_${lib} NAMES ${lib})
    if(NOT GEROSIM_OCCT_${lib})
      set(GEROSIM_STEP_FOUND OFF)
    endif()
    list(APPEND GEROSIM_OCCT_LIBRARIES ${GEROSIM_OCCT_${lib}})
  endforeach()
  if(GEROSIM_STEP_FOUND)
    set(GEROSIM_STEP_FOUND ON)
    message(STATUS "gerosim: STEP support on (OpenCASCADE in ${OpenCASCADE_INCLUDE_DIR})")
  else()
    set(GEROSIM_STEP_FOUND OFF)
    message(STATUS "gerosim: OpenCASCADE not found (Debian: libocct-data-exchange-dev): STEP files are refused")
  endif()
endif()

# dxflib ships a static library and a pkg-config file, no CMake package.
find_library(DXFLIB_LIBRARY NAMES dxflib)
find_path(DXFLIB_INCLUDE_DIR NAMES dl_dxf.h PATH_SUFFIXES dxflib)
if(NOT DXFLIB_LIBRARY OR NOT DXFLIB_INCLUDE_DIR)
  message(FATAL_ERROR "gerosim needs dxflib: install the Debian package 'libdxflib-dev'")
endif()
add_library(gerosim_dxflib INTERFACE)
target_include_directories(gerosim_dxflib SYSTEM INTERFACE ${DXFLIB_INCLUDE_DIR})
target_link_libraries(gerosim_dxflib INTERFACE ${DXFLIB_LIBRARY})
# The static geometry library needs it at the consumer's link too: exported with it.
set_target_properties(gerosim_dxflib PROPERTIES EXPORT_NAME dxflib)
install(TARGETS gerosim_dxflib EXPORT gerosimTargets)

if(GEROSIM_BUILD_TESTS)
  gerosim_require(GTest "libgtest-dev")
endif()
if(GEROSIM_BUILD_BENCHMARKS)
  gerosim_require(benchmark "libbenchmark-dev")
endif()

# Warnings for our own targets only.
function(gerosim_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
endfunction()
