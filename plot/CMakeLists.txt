# gerosim::plot: dependency-free SVG line charts and polygon drawings for the apps' pictures.
add_library(gerosim_plot src/svg.cpp)
add_library(gerosim::plot ALIAS gerosim_plot)
target_include_directories(gerosim_plot PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gerosim_plot PRIVATE fmt::fmt)
gerosim_warnings(gerosim_plot)

# Installed with its public headers as gerosim::plot (cmake/gerosimConfig.cmake.in, docs/api.md).
set_target_properties(gerosim_plot PROPERTIES EXPORT_NAME plot POSITION_INDEPENDENT_CODE ON)
install(TARGETS gerosim_plot EXPORT gerosimTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
