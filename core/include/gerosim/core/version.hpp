#pragma once
// Version of gerosim and the git commit it was built from (set at configure time).
#include <string_view>

namespace gerosim {
std::string_view version();     ///< e.g. "0.1.0"
std::string_view git_commit();  ///< short hash, or "unknown" outside a git checkout
}  // namespace gerosim
