#pragma once
// Shared by the libFuzzer harnesses: each input is written to a file (the readers take paths)
// in a private folder that also holds copies of the G78 example files, so that fuzzed case,
// operating and study files can name real CAD files and tables. A gerosim::Error is the clean
// rejection every reader must give; any other exception is a finding (the apps would report
// it as an internal error), so it aborts and libFuzzer keeps the input.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "gerosim/core/error.hpp"

#ifndef GEROSIM_MESHES_DIR
#error "GEROSIM_MESHES_DIR must name the meshes folder"
#endif

namespace gerosim::fuzz {

inline const std::filesystem::path& workdir() {
  static const std::filesystem::path dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("gerosim_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(GEROSIM_MESHES_DIR) / "g78"))
      std::filesystem::copy_file(e.path(), d / e.path().filename(), std::filesystem::copy_options::overwrite_existing);
    return d;
  }();
  return dir;
}

inline std::filesystem::path write_input(const uint8_t* data, size_t size, const std::string& name) {
  const auto path = workdir() / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                 static_cast<std::streamsize>(size));
  return path;
}

template <class F>
void expect_clean(F&& f) {
  try {
    f();
  } catch (const gerosim::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: not a gerosim error: %s\n", e.what());
    std::abort();
  }
}

}  // namespace gerosim::fuzz
