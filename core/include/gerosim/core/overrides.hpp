#pragma once
// Keys of a case or operating file set from outside it, without the TOML parser's headers.
#include <string>
#include <vector>

namespace gerosim {

/// One key set from outside the file (Python's overrides, the CLI's --set): `key` dotted
/// ("leakage.film_port_side_um"), `value` a TOML value ("15", "true", "\"ISO VG 46\"",
/// "[1000, 2000]"). Applied by apply_overrides (toml_section.hpp).
struct TomlOverride {
  std::string key, value;
};
using TomlOverrides = std::vector<TomlOverride>;

/// "KEY=VALUE" (the CLI's --set) split at the first '='; InputError naming the text otherwise.
TomlOverride parse_override(const std::string& assignment);

}  // namespace gerosim
