#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>

#include "run_app.hpp"

namespace gerosim::apps {

void print_progress(const char* what, int done, int total, const std::string& detail) {
  static const bool terminal = ::isatty(STDERR_FILENO) != 0;
  const int percent = total > 0 ? done * 100 / total : 100;
  if (terminal) {
    std::fputs(fmt::format("\r{}: {:3d}% ({}/{}){}\033[K", what, percent, done, total, detail).c_str(), stderr);
    if (done >= total) std::fputs("\n", stderr);
  } else if (percent % 10 == 0 || done >= total) {
    static int last = -1;
    if (percent != last) std::fputs(fmt::format("{}: {}% ({}/{}){}\n", what, percent, done, total, detail).c_str(), stderr);
    last = percent;
  }
  std::fflush(stderr);
}

}  // namespace gerosim::apps
