# gerosim::table: the versioned binary geometry table (docs/table-format.md). It is all the
# solver reads of the geometry, so it must never depend on CGAL.
add_library(gerosim_table src/table.cpp src/table_csv.cpp)
add_library(gerosim::table ALIAS gerosim_table)
target_include_directories(gerosim_table PUBLIC include)
target_link_libraries(gerosim_table PUBLIC gerosim::core PRIVATE Boost::boost nlohmann_json::nlohmann_json fmt::fmt)
gerosim_warnings(gerosim_table)
