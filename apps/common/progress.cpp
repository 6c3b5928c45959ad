#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "run_app.hpp"

namespace gerosim::apps {

namespace {
// "8 s", "3 min 20 s", "1 h 05 min".
std::string span(double seconds) {
  if (seconds < 10) return fmt::format("{:.1f} s", seconds);
  if (seconds < 90) return fmt::format("{:.0f} s", seconds);
  if (seconds < 5400) return fmt::format("{:.0f} min {:02.0f} s", std::floor(seconds / 60), std::fmod(seconds, 60));
  return fmt::format("{:.0f} h {:02.0f} min", std::floor(seconds / 3600), std::fmod(seconds / 60, 60));
}
}  // namespace

void print_progress(const char* what, int done, int total, const std::string& given_detail) {
  static const bool terminal = ::isatty(STDERR_FILENO) != 0;
  // The phase's clock starts at its first line: elapsed time and, from the rate so far, the rest.
  static std::string phase;
  static std::chrono::steady_clock::time_point start;
  if (phase != what || done == 0) phase = what, start = std::chrono::steady_clock::now();
  std::string detail = given_detail;
  if (detail.empty() && done > 0) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    detail = done < total ? fmt::format(", {} so far, about {} left", span(elapsed), span(elapsed / done * (total - done)))
                          : fmt::format(", {}", span(elapsed));
  }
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
