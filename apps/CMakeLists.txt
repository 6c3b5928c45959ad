# Apps are thin: argument parsing over library calls, one catch site (common/run_app.hpp).
add_library(gerosim_app_common STATIC common/progress.cpp)
target_include_directories(gerosim_app_common PUBLIC common)
target_link_libraries(gerosim_app_common PUBLIC gerosim::core CLI11::CLI11 fmt::fmt)

add_executable(gerosim-geom gerosim-geom/main.cpp)
target_link_libraries(gerosim-geom PRIVATE gerosim_app_common gerosim::geometry gerosim::table fmt::fmt)
gerosim_warnings(gerosim-geom)
install(TARGETS gerosim-geom)

add_executable(gerosim-solve gerosim-solve/main.cpp)
target_link_libraries(gerosim-solve PRIVATE gerosim_app_common gerosim::solver gerosim::table fmt::fmt)
gerosim_warnings(gerosim-solve)
install(TARGETS gerosim-solve)
