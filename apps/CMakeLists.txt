# Apps are thin: argument parsing over library calls, one catch site (common/run_app.hpp).
add_library(gerosim_app_common STATIC common/progress.cpp)
target_include_directories(gerosim_app_common PUBLIC common)
target_link_libraries(gerosim_app_common PUBLIC gerosim::core CLI11::CLI11 fmt::fmt)

add_executable(gerosim-geom gerosim-geom/main.cpp)
target_link_libraries(gerosim-geom PRIVATE gerosim_app_common gerosim::geometry gerosim::table fmt::fmt nlohmann_json::nlohmann_json)
gerosim_warnings(gerosim-geom)
install(TARGETS gerosim-geom)

add_executable(gerosim-solve gerosim-solve/main.cpp)
target_link_libraries(gerosim-solve PRIVATE gerosim_app_common gerosim::solver gerosim::table gerosim::report fmt::fmt)
gerosim_warnings(gerosim-solve)
install(TARGETS gerosim-solve)

add_executable(gerosim-stackup gerosim-stackup/main.cpp gerosim-stackup/cluster.cpp)
target_link_libraries(gerosim-stackup PRIVATE gerosim_app_common gerosim::stackup gerosim::table gerosim::report fmt::fmt
  nlohmann_json::nlohmann_json)
if(MPI_CXX_FOUND)
  target_link_libraries(gerosim-stackup PRIVATE MPI::MPI_CXX)
  target_compile_definitions(gerosim-stackup PRIVATE GEROSIM_WITH_MPI)
endif()
gerosim_warnings(gerosim-stackup)
install(TARGETS gerosim-stackup)
