// Keys of a case or operating file set from outside it (Python's overrides, the CLI's --set).
#include <fmt/format.h>

#include "gerosim/core/toml_section.hpp"

namespace gerosim {

namespace {
// `from` into `into`, table by table; a value replaces a value, a table is merged into a table.
// Moved, not copied: toml++ drops a node's source (which names the override in errors) on copy.
void merge(toml::table& into, toml::table& from, const std::string& origin) {
  for (auto&& [key, node] : from) {
    toml::node* existing = into.get(key);
    if (existing && existing->is_table() && node.is_table()) {
      merge(*existing->as_table(), *node.as_table(), origin);
    } else if (existing && existing->is_table() != node.is_table()) {
      throw InputError(fmt::format("{}: '{}' is a {} in the file; the override gives a {}", origin, key.str(),
                                   existing->is_table() ? "section" : "value", node.is_table() ? "section" : "value"));
    } else {
      into.insert_or_assign(key, std::move(node));
    }
  }
}
}  // namespace

TomlOverride parse_override(const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  auto trim = [](std::string t) {
    t.erase(0, t.find_first_not_of(" \t"));
    t.erase(t.find_last_not_of(" \t") + 1);
    return t;
  };
  if (eq == std::string::npos || trim(assignment.substr(0, eq)).empty() || trim(assignment.substr(eq + 1)).empty())
    throw InputError(fmt::format("--set '{}': expected KEY=VALUE, e.g. leakage.film_port_side_um=15", assignment));
  return {trim(assignment.substr(0, eq)), trim(assignment.substr(eq + 1))};
}

void apply_overrides(toml::table& root, const std::vector<TomlOverride>& overrides) {
  for (const TomlOverride& o : overrides) {
    const std::string origin = fmt::format("{}'{} = {}'", override_origin_prefix, o.key, o.value);
    if (o.key.empty() || o.key.find_first_of(" \t\n=[]\"'#") != std::string::npos)
      throw InputError(fmt::format("{}: the key must be dotted names such as leakage.film_port_side_um", origin));
    const std::string text = o.key + " = " + o.value;
    check_toml_key_parts(text, origin);
    try {
      toml::table parsed = toml::parse(text, origin);
      merge(root, parsed, origin);
    } catch (const toml::parse_error& e) {
      throw InputError(fmt::format("{}: {} (a value is written as in the file: 15, true, \"text\", [1, 2])", origin,
                                   std::string(e.description())));
    }
  }
}

}  // namespace gerosim
