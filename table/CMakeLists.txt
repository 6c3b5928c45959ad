# gerosim::table: the versioned binary geometry table (docs/table-format.md). It is all the
# solver reads of the geometry, so it must never depend on CGAL.
add_library(gerosim_table src/table.cpp src/table_csv.cpp)
add_library(gerosim::table ALIAS gerosim_table)
target_include_directories(gerosim_table PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gerosim_table PUBLIC gerosim::core PRIVATE Boost::boost nlohmann_json::nlohmann_json fmt::fmt ZLIB::ZLIB)
gerosim_warnings(gerosim_table)

# Installed with its public headers as gerosim::table (cmake/gerosimConfig.cmake.in, docs/api.md).
set_target_properties(gerosim_table PROPERTIES EXPORT_NAME table POSITION_INDEPENDENT_CODE ON)
install(TARGETS gerosim_table EXPORT gerosimTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
