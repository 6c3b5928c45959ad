#include "gerosim/geometry/case_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "gerosim/core/error.hpp"
#include "gerosim/geometry/cad_io.hpp"

namespace gerosim::geometry {

namespace {

namespace fs = std::filesystem;

// Typed access to one TOML table with errors that point at the offending line.
class Section {
public:
  Section(const toml::table& table, std::string name, const fs::path& file)
      : table_(table), name_(std::move(name)), file_(file) {}

  const toml::table& table() const { return table_; }

  [[noreturn]] void fail(const toml::node* node, const std::string& what) const {
    const auto& source = node ? node->source() : table_.source();
    throw InputError(file_.string(), static_cast<int>(source.begin.line),
                     static_cast<int>(source.begin.column), what);
  }
  std::string key(const std::string& k) const { return name_.empty() ? k : name_ + "." + k; }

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
      fail(node, fmt::format("'{}' = {} is out of range: expected {} {} and <= {}", key(k), *v,
                             exclusive_lo ? ">" : ">=", lo, hi));
    return *v;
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
  std::optional<Vec2> point(const char* k) const {
    const toml::node* node = table_.get(k);
    if (!node) return std::nullopt;
    const toml::array* a = node->as_array();
    if (!a || a->size() != 2 || !(*a)[0].value<double>() || !(*a)[1].value<double>())
      fail(node, fmt::format("'{}' must be a pair of numbers [x, y]", key(k)));
    return Vec2{*(*a)[0].value<double>(), *(*a)[1].value<double>()};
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

private:
  const toml::table& table_;
  std::string name_;
  const fs::path& file_;
};

double unit_scale(const Section& s) {
  const std::string units = s.text("units", "mm");
  if (units == "mm") return 1.0;
  if (units == "m") return 1000.0;
  if (units == "in") return 25.4;
  if (units == "cm") return 10.0;
  s.fail(s.table().get("units"), fmt::format("units = '{}' is not known: expected \"mm\", \"cm\", \"m\" or \"in\"", units));
}

// A profile from a CAD file, moved into its own frame (axis at origin) and converted to mm.
Profile load_profile(const Section& s, LoopRole role, const fs::path& case_dir, std::vector<fs::path>& files) {
  s.allow({"file", "units", "axis", "rotation_deg", "pick_point", "slice_z"});
  const fs::path file = case_dir / s.text("file", std::nullopt);
  const double scale = unit_scale(s);
  const Vec2 axis = s.point("axis").value_or(Vec2{});
  const double rotation = s.number("rotation_deg", 0.0, -360, 360);
  CadReadOptions options;
  if (s.has("slice_z")) options.slice_z = s.number("slice_z", std::nullopt);
  options.arc_resolution = 0.02 / scale;
  files.push_back(file);
  const std::vector<Profile> loops = read_cad_loops(file, options);
  Profile profile = pick_loop(loops, role, s.point("pick_point"), file.string());
  const Pose to_frame{{0, 0}, rotation * 3.14159265358979323846 / 180};
  for (Vec2& p : profile.points) p = to_frame.apply((p - axis) * scale);
  double extent = 0;
  for (Vec2 p : profile.points) extent = std::max(extent, norm(p));
  if (extent < 1.0 || extent > 2000.0)
    throw InputError(fmt::format("{}: the profile reaches {:.6g} mm from its axis after converting "
                                 "with units = '{}'; that is not a plausible pump size (1 mm to 2 m): "
                                 "check 'units' and 'axis'",
                                 file.string(), extent, s.text("units", "mm")));
  profile.source = file.string();
  return profile;
}

std::string to_json(const toml::table& table) {
  std::ostringstream out;
  out << toml::json_formatter{table};
  return out.str();
}

}  // namespace

Case load_case(const fs::path& path) {
  toml::table root;
  try {
    root = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    if (!fs::exists(path)) throw InputError(fmt::format("{}: case file not found", path.string()));
    throw InputError(path.string(), static_cast<int>(e.source().begin.line),
                     static_cast<int>(e.source().begin.column), std::string(e.description()));
  }
  Case c;
  c.path = path;
  c.case_json = to_json(root);
  const fs::path dir = path.parent_path();
  const Section top(root, "", path);
  top.allow({"name", "description", "rotors", "ports", "generator", "placement", "grid", "gaps"});
  c.name = top.text("name", path.stem().string());
  c.description = top.text("description", "");
  PumpDesign& d = c.design;

  const Section placement = top.sub("placement", false);
  placement.allow({"eccentricity_mm", "inner_offset_mm", "outer_offset_mm", "relative_rotation_deg",
                   "contact_rotation", "contact_gap_mm"});
  const Section grid = top.sub("grid", false);
  grid.allow({"angle_steps"});
  c.angle_steps = grid.integer("angle_steps", 1440, 16, 1000000);
  const Section gaps = top.sub("gaps", false);
  gaps.allow({"length_factor"});
  d.gap_length_factor = gaps.number("length_factor", 0.1, 0.0, 10.0, true);

  if (top.has("generator")) {
    const Section g = top.sub("generator", true);
    g.allow({"inner_teeth", "eccentricity_mm", "arc_radius_mm", "arc_centre_radius_mm", "root_radius_mm",
             "width_mm", "tip_clearance_mm", "resolution_mm", "port_resolution_mm"});
    GerotorParameters p;
    p.inner_teeth = g.integer("inner_teeth", std::nullopt, 3, 40);
    p.eccentricity_mm = g.number("eccentricity_mm", std::nullopt, 0, 1e3, true);
    p.arc_radius_mm = g.number("arc_radius_mm", std::nullopt, 0, 1e3, true);
    p.arc_centre_radius_mm = g.number("arc_centre_radius_mm", std::nullopt, 0, 1e4, true);
    p.root_radius_mm = g.number("root_radius_mm", std::nullopt, 0, 1e4, true);
    p.width_mm = g.number("width_mm", std::nullopt, 0, 1e4, true);
    p.tip_clearance_mm = g.number("tip_clearance_mm", 0.0, 0, 10);
    p.resolution_mm = g.number("resolution_mm", 0.1, 0, 10, true);
    const GerotorProfiles rotors = generate_rotors(p);
    GerotorParameters port_params = p;
    port_params.resolution_mm = g.number("port_resolution_mm", 2 * p.resolution_mm, 0, 10, true);
    const PortProfiles ports = generate_ports(port_params, {});
    d.inner = rotors.inner, d.outer = rotors.outer;
    d.suction = ports.suction, d.delivery = ports.delivery;
    d.inner_teeth = p.inner_teeth;
    d.width_mm = p.width_mm;
    d.placement.eccentricity_mm = p.eccentricity_mm;
    c.generator = p;
    if (top.has("rotors") || top.has("ports"))
      top.fail(root.get("generator"), "give either [generator] or [rotors] and [ports], not both");
  } else {
    const Section rotors = top.sub("rotors", true);
    rotors.allow({"inner_teeth", "width_mm", "inner", "outer"});
    d.inner_teeth = rotors.integer("inner_teeth", std::nullopt, 3, 40);
    d.width_mm = rotors.number("width_mm", std::nullopt, 0, 1e4, true);
    d.inner = load_profile(rotors.sub("inner", true), LoopRole::rotor_outline, dir, c.cad_files);
    d.outer = load_profile(rotors.sub("outer", true), LoopRole::rotor_working, dir, c.cad_files);
    const Section ports = top.sub("ports", true);
    ports.allow({"suction", "delivery", "exact_booleans"});
    d.exact_port_booleans = ports.boolean("exact_booleans", false);
    d.suction = load_profile(ports.sub("suction", true), LoopRole::port, dir, c.cad_files);
    d.delivery = load_profile(ports.sub("delivery", true), LoopRole::port, dir, c.cad_files);
    d.placement.eccentricity_mm = placement.number("eccentricity_mm", std::nullopt, 0, 1e3, true);
  }
  if (placement.has("eccentricity_mm"))
    d.placement.eccentricity_mm = placement.number("eccentricity_mm", std::nullopt, 0, 1e3, true);
  d.placement.inner_offset_mm = placement.point("inner_offset_mm").value_or(Vec2{});
  d.placement.outer_offset_mm = placement.point("outer_offset_mm").value_or(Vec2{});
  d.placement.relative_rotation_deg = placement.number("relative_rotation_deg", 0.0, -360, 360);
  d.placement.contact_rotation = placement.boolean("contact_rotation", false);
  d.placement.contact_gap_mm = placement.number("contact_gap_mm", 1e-4, 0, 1, true);
  return c;
}

}  // namespace gerosim::geometry
