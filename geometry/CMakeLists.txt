# gerosim::geometry: profiles, CAD input, placement, displacement chambers and their features,
# the table build (docs/architecture.md). CGAL is confined to outline/exact.cpp, outline/triangulate.cpp and cad/stl.cpp
# (its headers compile slowly).
add_library(gerosim_geometry
  # cad/: CAD files to closed loops, one reader per format behind read_cad_loops()
  src/cad/read_cad_loops.cpp
  src/cad/txt.cpp
  src/cad/stl.cpp
  src/cad/stl_slice.cpp
  src/cad/dxf.cpp
  src/cad/dxf_guard.cpp
  src/cad/chain_segments.cpp
  src/cad/spline.cpp
  # outline/: profiles and their algebra, exact predicates, closest points, the generator
  src/outline/profile.cpp
  src/outline/offset.cpp
  src/outline/exact.cpp
  src/outline/triangulate.cpp
  src/outline/closest_point.cpp
  src/outline/generator.cpp
  # pump/: placement, contact, seals, chambers and their features over angle
  src/pump/rotor_pair.cpp
  src/pump/seals.cpp
  src/pump/seal_continuity.cpp
  src/pump/contact.cpp
  src/pump/gap_features.cpp
  src/pump/chambers.cpp
  src/pump/pump.cpp
  # films/: the face films' networks
  src/films/face_film.cpp
  # ports/: the port plate designer, relief grooves, port timing
  src/ports/port_plate.cpp
  src/ports/groove.cpp
  src/ports/timing.cpp
  # table/: the geometry table of a case
  src/table/table_build.cpp
  # audit/: the checks of a pump and its pictures
  src/audit/audit.cpp
  src/audit/render.cpp
  src/audit/vtk.cpp
  # case/: case files (TOML) to a pump's description
  src/case/case_file.cpp
  src/case/generated_pump.cpp)
add_library(gerosim::geometry ALIAS gerosim_geometry)
target_include_directories(gerosim_geometry PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> PRIVATE src)
target_link_libraries(gerosim_geometry
  PUBLIC gerosim::core gerosim::table
  PRIVATE gerosim::plot
  PRIVATE CGAL::CGAL Boost::boost fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus
          gerosim_dxflib Threads::Threads Eigen3::Eigen)
gerosim_warnings(gerosim_geometry)
# Boost.Graph inside CGAL's slicer trips GCC 12's flow analysis; not our code.
set_source_files_properties(src/cad/stl.cpp
  src/cad/stl_slice.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")

# STEP through OpenCASCADE, optional like MPI (scripts/install-deps.sh installs it, CI builds it).
# The OpenCASCADE code is a module loaded with dlopen in a child process (src/cad/step.cpp):
# nothing links OpenCASCADE, so no process pays for loading it unless it reads a STEP file.
if(GEROSIM_STEP_FOUND)
  add_library(gerosim_step MODULE src/cad/step_module.cpp)
  set_target_properties(gerosim_step PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
                        CXX_VISIBILITY_PRESET hidden)
  target_include_directories(gerosim_step SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
  target_include_directories(gerosim_step PRIVATE ${PROJECT_SOURCE_DIR}/core/include)  # caps only
  target_link_libraries(gerosim_step PRIVATE ${GEROSIM_OCCT_LIBRARIES})
  install(TARGETS gerosim_step LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/gerosim)
  target_sources(gerosim_geometry PRIVATE src/cad/step.cpp)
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
