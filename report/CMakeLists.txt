# gerosim::report: one self-contained HTML page of a result set (inputs, validity, key figures,
# tables, every plot inline), read from the files the set wrote; the apps' --report and
# `gerosim-solve report DIR` (docs/report.md).
add_library(gerosim_report src/html_report.cpp src/inputs.cpp)
add_library(gerosim::report ALIAS gerosim_report)
target_include_directories(gerosim_report PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gerosim_report PUBLIC gerosim::core PRIVATE gerosim::plot fmt::fmt nlohmann_json::nlohmann_json)
gerosim_warnings(gerosim_report)

set_target_properties(gerosim_report PROPERTIES EXPORT_NAME report POSITION_INDEPENDENT_CODE ON)
install(TARGETS gerosim_report EXPORT gerosimTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
