#include "gerosim/core/error.hpp"

#include <fmt/format.h>

namespace gerosim {

namespace {
std::string located(const std::string& file, int line, int column, const std::string& what) {
  if (line > 0 && column > 0) return fmt::format("{}:{}:{}: {}", file, line, column, what);
  if (line > 0) return fmt::format("{}:{}: {}", file, line, what);
  return fmt::format("{}: {}", file, what);
}
}  // namespace

InputError::InputError(const std::string& file, int line, int column, const std::string& what)
    : Error(ExitCode::input, located(file, line, column, what)) {}

}  // namespace gerosim
