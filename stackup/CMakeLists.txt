# gerosim::stackup: tolerance stack-up studies (study files, sampling, in-process geometry and
# solve per sample, the SQLite results store, statistics, sensitivities, plots) and port-timing
# optimisation with NLopt over the same study files.
add_library(gerosim_stackup src/study.cpp src/sample.cpp src/store.cpp src/analysis.cpp src/report.cpp src/run.cpp src/optimise.cpp)
add_library(gerosim::stackup ALIAS gerosim_stackup)
target_include_directories(gerosim_stackup PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gerosim_stackup
  PUBLIC gerosim::core gerosim::geometry gerosim::solver
  PRIVATE gerosim::plot NLopt::nlopt SQLite::SQLite3 Eigen3::Eigen Boost::boost fmt::fmt nlohmann_json::nlohmann_json)
gerosim_warnings(gerosim_stackup)

# Installed with its public headers as gerosim::stackup (cmake/gerosimConfig.cmake.in, docs/api.md).
set_target_properties(gerosim_stackup PROPERTIES EXPORT_NAME stackup POSITION_INDEPENDENT_CODE ON)
install(TARGETS gerosim_stackup EXPORT gerosimTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
