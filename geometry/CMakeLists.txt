# gerosim::geometry: profiles, CAD input, placement, displacement chambers and their features,
# the table build. CGAL is confined to exact.cpp and cad_stl.cpp (its headers compile slowly).
add_library(gerosim_geometry
  src/profile.cpp
  src/generator.cpp
  src/pump.cpp
  src/exact.cpp
  src/cad_txt.cpp
  src/cad_stl.cpp
  src/cad_dxf.cpp
  src/spline.cpp
  src/case_file.cpp
  src/table_build.cpp
  src/audit.cpp
  src/render.cpp)
add_library(gerosim::geometry ALIAS gerosim_geometry)
target_include_directories(gerosim_geometry PUBLIC include PRIVATE src)
target_link_libraries(gerosim_geometry
  PUBLIC gerosim::core gerosim::table
  PRIVATE gerosim::plot
  PRIVATE CGAL::CGAL Boost::boost fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus
          gerosim_dxflib Threads::Threads)
gerosim_warnings(gerosim_geometry)
# Boost.Graph inside CGAL's slicer trips GCC 12's flow analysis; not our code.
set_source_files_properties(src/cad_stl.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")

# STEP through OpenCASCADE, optional like MPI (scripts/install-deps.sh installs it, CI builds it).
if(GEROSIM_STEP_FOUND)
  target_sources(gerosim_geometry PRIVATE src/cad_step.cpp)
  target_compile_definitions(gerosim_geometry PUBLIC GEROSIM_WITH_STEP)
  target_include_directories(gerosim_geometry SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
  target_link_libraries(gerosim_geometry PRIVATE ${GEROSIM_OCCT_LIBRARIES})
endif()
