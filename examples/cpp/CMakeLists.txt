# A program built against the installed gerosim package (docs/api.md):
#   cmake --install build --prefix /opt/gerosim
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=/opt/gerosim && cmake --build build-example
#   build-example/solve_one meshes/g78/g78.toml
cmake_minimum_required(VERSION 3.25)
project(gerosim_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(gerosim 0.1 REQUIRED)
add_executable(solve_one solve_one.cpp)
target_link_libraries(solve_one PRIVATE gerosim::geometry gerosim::solver)
