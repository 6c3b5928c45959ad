#pragma once
// Typed access to one TOML table (toml++) with errors that point at file:line:column, and
// unknown keys refused, shared by every gerosim input file reader.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <toml++/toml.h>
#include <utility>
#include <vector>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/core/overrides.hpp"
#include "gerosim/core/ranges.hpp"
#include "gerosim/core/text_file.hpp"

namespace gerosim {

namespace fs = std::filesystem;

/// A point in a plane read from a TOML pair [x, y].
struct TomlPair {
  double x = 0, y = 0;
};

/// How a value set from outside a file names its source (apply_overrides): errors on it point
/// at the override, not at a line of the file.
inline constexpr std::string_view override_origin_prefix = "override ";

// Typed access to one TOML table with errors that point at the offending line.
class Section {
public:
  Section(const toml::table& table, std::string name, const fs::path& file)
      : table_(table), name_(std::move(name)), file_(file) {}

  const toml::table& table() const { return table_; }

  [[noreturn]] void fail(const toml::node* node, const std::string& what) const {
    const auto& source = node ? node->source() : table_.source();
    throw InputError(origin(source), static_cast<int>(source.begin.line), static_cast<int>(source.begin.column), what);
  }
  std::string key(const std::string& k) const { return name_.empty() ? k : name_ + "." + k; }
  /// "file:line:column" of a node (of the section if null), as errors name it.
  std::string where(const toml::node* node) const {
    const auto& source = node ? node->source() : table_.source();
    return fmt::format("{}:{}:{}", origin(source), source.begin.line, source.begin.column);
  }
  /// The file a node came from: this section's, or the override that set it (apply_overrides).
  std::string origin(const toml::source_region& source) const {
    return source.path && source.path->rfind(override_origin_prefix, 0) == 0 ? *source.path : file_.string();
  }
  const std::string& name() const { return name_; }

  /// Unknown keys are errors: a typo must not silently fall back to a default.
  void allow(std::initializer_list<const char*> keys) const {
    std::set<std::string> allowed(keys.begin(), keys.end());
    for (const auto& [k, node] : table_)
      if (!allowed.count(std::string(k.str())))
        fail(&node, fmt::format("unknown key '{}'", key(std::string(k.str()))));
  }
  bool has(const char* k) const { return table_.contains(k); }

  double number(const char* k, std::optional<double> fallback, double lo = -1e300, double hi = 1e300,
                bool exclusive_lo = false) const {
    const toml::node* node = table_.get(k);
    if (!node) {
      if (!fallback) fail(nullptr, fmt::format("missing required key '{}' in [{}]", k, name_));
      return *fallback;
    }
    std::optional<double> v = node->value<double>();
    if (!v) fail(node, fmt::format("'{}' must be a number", key(k)));
    if (!std::isfinite(*v) || *v < lo || *v > hi || (exclusive_lo && *v == lo))
      fail(node, fmt::format("'{}' = {} is out of range: expected {} {:.6g} and <= {:.6g}", key(k), *v,
                             exclusive_lo ? ">" : ">=", lo, hi));
    return *v;
  }
  /// A quantity of the shared table of ranges (gerosim/core/ranges.hpp).
  double number(const char* k, std::optional<double> fallback, const Range& range) const {
    return number(k, fallback, range.lo, range.hi, range.open_lo);
  }
  int integer(const char* k, std::optional<int> fallback, int lo, int hi) const {
    const toml::node* node = table_.get(k);
    if (!node) {
      if (!fallback) fail(nullptr, fmt::format("missing required key '{}' in [{}]", k, name_));
      return *fallback;
    }
    std::optional<int64_t> v = node->value<int64_t>();
    if (!v || !node->is_integer()) fail(node, fmt::format("'{}' must be an integer", key(k)));
    if (*v < lo || *v > hi)
      fail(node, fmt::format("'{}' = {} is out of range: expected {} to {}", key(k), *v, lo, hi));
    return static_cast<int>(*v);
  }
  bool boolean(const char* k, bool fallback) const {
    const toml::node* node = table_.get(k);
    if (!node) return fallback;
    if (!node->is_boolean()) fail(node, fmt::format("'{}' must be true or false", key(k)));
    return *node->value<bool>();
  }
  std::string text(const char* k, std::optional<std::string> fallback) const {
    const toml::node* node = table_.get(k);
    if (!node) {
      if (!fallback) fail(nullptr, fmt::format("missing required key '{}' in [{}]", k, name_));
      return *fallback;
    }
    if (!node->is_string()) fail(node, fmt::format("'{}' must be a string", key(k)));
    return *node->value<std::string>();
  }
  std::optional<TomlPair> pair(const char* k) const {
    const toml::node* node = table_.get(k);
    if (!node) return std::nullopt;
    const toml::array* a = node->as_array();
    if (!a || a->size() != 2 || !(*a)[0].value<double>() || !(*a)[1].value<double>())
      fail(node, fmt::format("'{}' must be a pair of numbers [x, y]", key(k)));
    const TomlPair p{*(*a)[0].value<double>(), *(*a)[1].value<double>()};
    // Points in a CAD file's coordinates (mm, cm, m or in): a million of any is far outside a pump.
    constexpr double largest = 1e6;
    if (!(std::abs(p.x) <= largest && std::abs(p.y) <= largest))
      fail(node, fmt::format("'{}' = [{}, {}]: expected finite coordinates of magnitude at most {:g}", key(k), p.x, p.y,
                             largest));
    return p;
  }
  Section sub(const char* k, bool required) const {
    const toml::node* node = table_.get(k);
    if (!node) {
      if (required) fail(nullptr, fmt::format("missing required table [{}]", key(k)));
      static const toml::table empty;
      return Section(empty, key(k), file_);
    }
    if (!node->is_table()) fail(node, fmt::format("'{}' must be a table", key(k)));
    return Section(*node->as_table(), key(k), file_);
  }

  std::optional<std::vector<double>> numbers(const char* k, const Range& range) const {
    const auto values = numbers(k, range.lo, range.hi);
    if (values && range.open_lo)
      for (double v : *values)
        if (v == range.lo) fail(table_.get(k), fmt::format("'{}' holds {}: expected values {}", key(k), v, range.text()));
    return values;
  }
  /// An array of numbers, each checked against [lo, hi].
  std::optional<std::vector<double>> numbers(const char* k, double lo, double hi) const {
    const toml::node* node = table_.get(k);
    if (!node) return std::nullopt;
    const toml::array* a = node->as_array();
    if (!a || a->empty()) fail(node, fmt::format("'{}' must be a non-empty array of numbers", key(k)));
    std::vector<double> out;
    for (const auto& item : *a) {
      const auto v = item.value<double>();
      if (!v || !std::isfinite(*v) || *v < lo || *v > hi)
        fail(&item, fmt::format("'{}' holds a value that is not a number in [{}, {}]", key(k), lo, hi));
      out.push_back(*v);
    }
    return out;
  }
private:
  const toml::table& table_;
  std::string name_;
  const fs::path& file_;
};

/// Keys of more dotted parts than this are refused before toml++ sees them (it recurses per
/// part and its cost grows with the square of their number: 200 000 parts overflow the stack).
/// gerosim's own keys have at most 4.
constexpr int max_toml_key_parts = caps::toml_key_parts;

/// Throws InputError at the line of the first key (or table header) in `text` with more than
/// max_toml_key_parts dotted parts. Strings, comments and multi-line strings are skipped.
void check_toml_key_parts(std::string_view text, const fs::path& path);

/// Merges each override into `root`, replacing what the file says; errors (and the readers'
/// later errors on the values) name it as "override 'KEY = VALUE'".
void apply_overrides(toml::table& root, const std::vector<TomlOverride>& overrides);

/// Parses a TOML file; syntax errors become InputError at file:line:column.
inline toml::table parse_toml_file(const fs::path& path) {
  require_input_file(path, "TOML file");
  try {
    // A table where a case or operating file belongs (`gerosim-geom audit table.gtb`) is named as
    // such, not reported as binary text.
    char head[8] = {};
    std::ifstream(path, std::ios::binary).read(head, sizeof head);
    if (std::string_view(head, sizeof head) == std::string_view("GEROTBL\n", 8))
      throw InputError(fmt::format("{}: this is a gerosim geometry table (written by gerosim-geom build), not a TOML file: "
                                   "give the case or operating file here; a table goes where a command takes one "
                                   "(gerosim-solve run TABLE -c OPERATING, gerosim-geom audit CASE --table TABLE)",
                                   path.string()));
    const std::string text = read_text_file(path);
    check_toml_key_parts(text, path);
    return toml::parse(text, path.string());
  } catch (const toml::parse_error& e) {
    if (!fs::exists(path)) throw InputError(fmt::format("{}: file not found", path.string()));
    throw InputError(path.string(), static_cast<int>(e.source().begin.line), static_cast<int>(e.source().begin.column),
                     std::string(e.description()));
  }
}

}  // namespace gerosim
