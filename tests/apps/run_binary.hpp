#pragma once
// Runs a binary with arguments through the shell and captures exit code, stdout and stderr.
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace gerosim::test {

struct RunResult {
  int exit_code;
  std::string out, err;
};

inline RunResult run_binary(const std::string& binary, const std::string& arguments) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("gerosim_run_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string command = fmt::format("{} {} > {}/out 2> {}/err", binary, arguments, dir.string(), dir.string());
  const int status = std::system(command.c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir / "out"), slurp(dir / "err")};
}

}  // namespace gerosim::test
