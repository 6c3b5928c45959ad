#pragma once
// Scratch folders and whole-file reads for the tests that write files.
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace gerosim::test {

/// An empty folder TMP/gerosim_SUITE_PID/NAME, made anew.
inline std::filesystem::path scratch_folder(const std::string& suite, const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / fmt::format("gerosim_{}_{}", suite, ::getpid()) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace gerosim::test
