# gerosim::geometry: profiles, CAD input, placement, displacement chambers and their features,
# the table build. CGAL is confined to exact.cpp and cad_stl.cpp (its headers compile slowly).
add_library(gerosim_geometry
  src/profile.cpp
  src/generator.cpp
  src/pump.cpp
  src/exact.cpp
  src/closest_point.cpp
  src/cad_txt.cpp
  src/cad_stl.cpp
  src/stl_slice.cpp
  src/cad_dxf.cpp
  src/spline.cpp
  src/case_file.cpp
  src/table_build.cpp
  src/audit.cpp
  src/render.cpp
  src/face_film.cpp
  src/port_plate.cpp
  src/groove.cpp
  src/timing.cpp)
add_library(gerosim::geometry ALIAS gerosim_geometry)
target_include_directories(gerosim_geometry PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> PRIVATE src)
target_link_libraries(gerosim_geometry
  PUBLIC gerosim::core gerosim::table
  PRIVATE gerosim::plot
  PRIVATE CGAL::CGAL Boost::boost fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus
          gerosim_dxflib Threads::Threads Eigen3::Eigen)
gerosim_warnings(gerosim_geometry)
# Boost.Graph inside CGAL's slicer trips GCC 12's flow analysis; not our code.
set_source_files_properties(src/cad_stl.cpp
  src/stl_slice.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")

# STEP through OpenCASCADE, optional like MPI (scripts/install-deps.sh installs it, CI builds it).
# The OpenCASCADE code is a module loaded with dlopen in a child process (src/cad_step.cpp):
# nothing links OpenCASCADE, so no process pays for loading it unless it reads a STEP file.
if(GEROSIM_STEP_FOUND)
  add_library(gerosim_step MODULE src/step_module.cpp)
  set_target_properties(gerosim_step PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
                        CXX_VISIBILITY_PRESET hidden)
  target_include_directories(gerosim_step SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
  target_include_directories(gerosim_step PRIVATE ${PROJECT_SOURCE_DIR}/core/include)  # caps only
  target_link_libraries(gerosim_step PRIVATE ${GEROSIM_OCCT_LIBRARIES})
  install(TARGETS gerosim_step LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/gerosim)
  target_sources(gerosim_geometry PRIVATE src/cad_step.cpp)
  target_compile_definitions(gerosim_geometry PUBLIC GEROSIM_WITH_STEP
    PRIVATE GEROSIM_STEP_MODULE_BUILD="${PROJECT_BINARY_DIR}/lib/gerosim_step.so"
            GEROSIM_STEP_MODULE_INSTALLED="${CMAKE_INSTALL_FULL_LIBDIR}/gerosim/gerosim_step.so")
  target_link_libraries(gerosim_geometry PRIVATE ${CMAKE_DL_LIBS})
  add_dependencies(gerosim_geometry gerosim_step)
endif()

# Installed with its public headers as gerosim::geometry (cmake/gerosimConfig.cmake.in, docs/api.md).
set_target_properties(gerosim_geometry PROPERTIES EXPORT_NAME geometry POSITION_INDEPENDENT_CODE ON)
install(TARGETS gerosim_geometry EXPORT gerosimTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
