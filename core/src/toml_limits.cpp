#include <fmt/format.h>

#include "gerosim/core/toml_section.hpp"

namespace gerosim {

static_assert(TOML_MAX_NESTED_VALUES == caps::toml_nesting, "docs/input-ranges.md states toml++'s nesting limit");

namespace {

// Counts the dots of a key (before '=' or inside a table header) outside quotes, on one line.
int key_parts(std::string_view line) {
  std::size_t at = line.find_first_not_of(" \t");
  if (at == std::string_view::npos || line[at] == '#') return 0;
  const bool header = line[at] == '[';
  int parts = 1;
  char quote = 0;
  for (; at < line.size(); ++at) {
    const char c = line[at];
    if (quote) {
      if (c == '\\' && quote == '"') ++at;
      else if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '.') {
      ++parts;
    } else if (c == '=' || c == '#' || (header && c == ']')) {
      break;
    }
  }
  return parts;
}

}  // namespace

void check_toml_key_parts(std::string_view text, const fs::path& path) {
  bool in_multiline = false;
  int line_number = 0;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string_view line = text.substr(start, end - start);
    ++line_number;
    // A line that opens or closes a multi-line string toggles once per delimiter it holds.
    const bool was_inside = in_multiline;
    for (std::size_t at = 0; (at = line.find_first_of("\"'", at)) != std::string_view::npos;) {
      if (line.substr(at, 3) == "\"\"\"" || line.substr(at, 3) == "'''") {
        in_multiline = !in_multiline;
        at += 3;
      } else {
        ++at;
      }
    }
    if (!was_inside && key_parts(line) > max_toml_key_parts)
      throw InputError(path.string(), line_number, 1,
                       fmt::format("a key of {} dotted parts: gerosim reads keys of at most {} (its own have 4 at most)",
                                   key_parts(line), max_toml_key_parts));
    start = end + 1;
  }
}

}  // namespace gerosim
