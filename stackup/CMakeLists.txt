# gerosim::stackup: tolerance stack-up studies (study files, sampling, in-process geometry and
# solve per sample, the SQLite results store, statistics, sensitivities, plots).
add_library(gerosim_stackup src/study.cpp src/sample.cpp src/store.cpp src/analysis.cpp src/report.cpp src/run.cpp)
add_library(gerosim::stackup ALIAS gerosim_stackup)
target_include_directories(gerosim_stackup PUBLIC include)
target_link_libraries(gerosim_stackup
  PUBLIC gerosim::core gerosim::geometry gerosim::solver
  PRIVATE gerosim::plot SQLite::SQLite3 Eigen3::Eigen Boost::boost fmt::fmt nlohmann_json::nlohmann_json)
gerosim_warnings(gerosim_stackup)
