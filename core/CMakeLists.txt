# gerosim::core: errors and exit codes shared by all modules and apps, the version and git
# commit (in one translation unit), atomic file output.
find_package(Git QUIET)
set(GEROSIM_GIT_COMMIT "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE _commit OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _rc ERROR_QUIET)
  if(_rc EQUAL 0)
    set(GEROSIM_GIT_COMMIT ${_commit})
  endif()
endif()
configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)

add_library(gerosim_core src/error.cpp src/atomic_file.cpp src/folder_lock.cpp src/sha256.cpp src/parallel.cpp src/json_limits.cpp src/toml_limits.cpp src/toml_overrides.cpp src/readable.cpp src/text_file.cpp src/ranges.cpp ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_library(gerosim::core ALIAS gerosim_core)
target_include_directories(gerosim_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gerosim_core PUBLIC fmt::fmt tomlplusplus::tomlplusplus PRIVATE OpenSSL::Crypto Threads::Threads nlohmann_json::nlohmann_json)
gerosim_warnings(gerosim_core)

# Installed with its public headers as gerosim::core (cmake/gerosimConfig.cmake.in, docs/api.md).
set_target_properties(gerosim_core PROPERTIES EXPORT_NAME core POSITION_INDEPENDENT_CODE ON)
install(TARGETS gerosim_core EXPORT gerosimTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
