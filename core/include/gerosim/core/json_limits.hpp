#pragma once
// A depth limit for JSON read from files (table headers, manifests, journals): nlohmann::json
// parses recursively, so a header nested 100 000 deep would overflow the stack. The text is
// scanned first, without recursion.
#include <string_view>

#include "gerosim/core/ranges.hpp"

namespace gerosim {

/// Deeper than any JSON gerosim writes (at most 6 levels), far below what the stack can take.
constexpr int max_json_depth = caps::json_depth;

/// True if no array or object in `text` is nested deeper than `max_depth` (strings skipped).
bool json_depth_within(std::string_view text, int max_depth);

}  // namespace gerosim
