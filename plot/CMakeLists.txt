# gerosim::plot: dependency-free SVG line charts and polygon drawings for the apps' pictures.
add_library(gerosim_plot src/svg.cpp)
add_library(gerosim::plot ALIAS gerosim_plot)
target_include_directories(gerosim_plot PUBLIC include)
target_link_libraries(gerosim_plot PRIVATE fmt::fmt)
gerosim_warnings(gerosim_plot)
