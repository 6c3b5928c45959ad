#include "gerosim/geometry/case_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <sstream>
#include "gerosim/core/toml_section.hpp"

#include "gerosim/core/error.hpp"
#include "gerosim/core/ranges.hpp"
#include "gerosim/geometry/cad_io.hpp"

namespace gerosim::geometry {

namespace {
/// Displacements per axis of a table over outer-rotor positions (docs/input-ranges.md).
constexpr std::size_t max_position_values = caps::position_values;
}  // namespace

namespace {

namespace fs = std::filesystem;

std::optional<Vec2> point_of(const Section& s, const char* key) {
  if (auto p = s.pair(key)) return Vec2{p->x, p->y};
  return std::nullopt;
}

bool is_step_file(const fs::path& file) {
  const std::string ext = file.extension().string();
  return ext == ".step" || ext == ".stp" || ext == ".STEP" || ext == ".STP";
}

bool is_dxf_file(const fs::path& file) {
  const std::string ext = file.extension().string();
  return ext == ".dxf" || ext == ".DXF";
}

double unit_scale(const Section& s) {
  const std::string units = s.text("units", "mm");
  if (units == "mm") return 1.0;
  if (units == "m") return 1000.0;
  if (units == "in") return 25.4;
  if (units == "cm") return 10.0;
  s.fail(s.table().get("units"), fmt::format("units = '{}' is not known: expected \"mm\", \"cm\", \"m\" or \"in\"", units));
}

// The file's units: the case's `units`, else what a DXF file's header declares ($INSUNITS),
// else mm. A case that contradicts its file is obeyed with a warning (the case is the user's
// last word; the drawing's header is often a template's).
double file_unit_scale(const Section& s, const fs::path& file, Case& c) {
  const std::optional<LengthUnit> declared = is_dxf_file(file) && fs::is_regular_file(file) ? dxf_declared_unit(file) : std::nullopt;
  if (!declared) return unit_scale(s);
  if (!s.has("units")) {
    c.found_placements.push_back(fmt::format("[{}] units = \"{}\"  # the file's $INSUNITS = {}", s.name(), declared->name, declared->code));
    return declared->mm;
  }
  const double scale = unit_scale(s);
  if (std::abs(scale - declared->mm) > 1e-12 * declared->mm)
    c.warnings.push_back(fmt::format("{}: '{}' = '{}' overrides the file's own unit ($INSUNITS = {}, {}): the drawing is "
                                     "read {} times {}",
                                     s.where(s.table().get("units")), s.key("units"), s.text("units", "mm"), declared->code,
                                     declared->name, scale / declared->mm, scale > declared->mm ? "larger" : "smaller"));
  return scale;
}

// `axis` or `rotation_deg`: a value, or "auto" (found from the outline, rotors only).
bool is_auto(const Section& s, const char* key) {
  const toml::node* node = s.table().get(key);
  if (!node || !node->is_string()) return false;
  if (*node->value<std::string>() != "auto")
    s.fail(node, fmt::format("'{}' = '{}': expected {} or \"auto\"", s.key(key), *node->value<std::string>(),
                             std::string(key) == "axis" ? "[x, y]" : "a number"));
  return true;
}

// Port timing keys ([ports.designed] or [generator], docs/port-plate.md), defaults from PortTiming.
PortTiming read_port_timing(const Section& s, const fs::path& file) {
  PortTiming t;
  if (const toml::node* node = s.table().get("grooves")) {
    const toml::array* array = node->as_array();
    if (!array) s.fail(node, fmt::format("'{}' must be an array of tables [[{}]]", s.key("grooves"), s.key("grooves")));
    for (std::size_t i = 0; i < array->size(); ++i) {
      const toml::table* item = (*array)[i].as_table();
      if (!item) s.fail(&(*array)[i], fmt::format("'{}' must hold tables", s.key("grooves")));
      const Section g(*item, s.key(fmt::format("grooves[{}]", i)), file);
      g.allow({"port", "end", "shape", "length_mm", "width_mm", "depth_mm", "section_mm2"});
      GrooveSpec spec;
      auto choice = [&](const char* key, std::initializer_list<const char*> options, std::string fallback) {
        const std::string v = g.text(key, fallback);
        for (const char* o : options)
          if (v == o) return v;
        std::string list;
        for (const char* o : options) list += (list.empty() ? "\"" : " or \"") + std::string(o) + "\"";
        g.fail(g.table().get(key), fmt::format("'{}' = '{}': expected {}", g.key(key), v, list));
      };
      spec.port = choice("port", {"suction", "delivery"}, spec.port);
      spec.end = choice("end", {"opening", "closing"}, spec.end);
      spec.shape = choice("shape", {"v", "u", "law"}, spec.shape);
      spec.length_mm = g.number("length_mm", std::nullopt, 0, 100, true);
      spec.width_mm = g.number("width_mm", std::nullopt, 0, 100, true);
      if (spec.shape == "law") {
        if (g.has("depth_mm")) g.fail(g.table().get("depth_mm"), fmt::format("'{}' is not used by shape = \"law\" (the sections are given)", g.key("depth_mm")));
        spec.depth_mm = 0;
        const auto law = g.numbers("section_mm2", 0, 1e4);
        if (!law || law->size() < 2)
          g.fail(g.table().get("section_mm2"), fmt::format("'{}' needs 2 or more sections [mm2], kidney end to tip, for shape = \"law\"", g.key("section_mm2")));
        spec.section_mm2 = *law;
      } else {
        if (g.has("section_mm2")) g.fail(g.table().get("section_mm2"), fmt::format("'{}' is for shape = \"law\" only", g.key("section_mm2")));
        spec.depth_mm = g.number("depth_mm", std::nullopt, 0, 100, true);
      }
      t.grooves.push_back(spec);
    }
  }
  for (const PortTimingField& f : port_timing_fields()) t.*f.value = s.number(f.key, t.*f.value, f.lower, f.upper);
  return t;
}
constexpr std::initializer_list<const char*> port_timing_keys = {
    "land_tdc_deg", "land_bdc_deg", "precompression_deg", "predecompression_deg", "min_land_width_mm", "grooves",
    "end_radius_mm"};


// A profile from a CAD file, moved into its own frame (axis at origin) and converted to mm.
// `teeth` is the rotor's tooth count (0 for a port); rotor outlines are made star-shaped about
// their axis within its tolerance and then offset by `offset_mm`. What "auto" found goes to
// `found`, so that the audit can print it for the user to pin.
// How to read the file: the slice of an STL or STEP file, the arc resolution in file units.
CadReadOptions read_options(const Section& s, const fs::path& file, double scale) {
  if (is_step_file(file) && scale != 1.0)
    // OpenCASCADE already converts a STEP file's own length unit to mm; scaling again would
    // make an inch part 25.4 times too large.
    s.fail(s.table().get("units"), fmt::format("'{}' = '{}' cannot apply to {}: a STEP file states its own length "
                                               "unit and is read in mm (remove 'units')",
                                               s.key("units"), s.text("units", "mm"), file.filename().string()));
  CadReadOptions options;
  if (s.has("slice_z")) {
    const std::string ext = file.extension().string();
    if (ext != ".stl" && ext != ".STL" && !is_step_file(file))
      s.fail(s.table().get("slice_z"), fmt::format("'{}' applies to STL and STEP files only; {} is not one (remove it)",
                                                   s.key("slice_z"), file.filename().string()));
    options.slice_z = s.number("slice_z", std::nullopt);
  }
  if (s.has("axis_direction")) {
    if (!is_step_file(file))
      s.fail(s.table().get("axis_direction"),
             fmt::format("'{}' applies to STEP files only (STL and DXF are read in their XY plane); {} is not one (remove it)",
                         s.key("axis_direction"), file.filename().string()));
    const std::vector<double> d = *s.numbers("axis_direction", -1e6, 1e6);
    if (d.size() != 3 || !(std::hypot(d[0], d[1], d[2]) > 1e-9))
      s.fail(s.table().get("axis_direction"), fmt::format("'{}': expected a direction [x, y, z] of three numbers, not all zero",
                                                          s.key("axis_direction")));
    options.axis_direction = std::array<double, 3>{d[0], d[1], d[2]};
  }
  options.arc_resolution = 0.02 / scale;
  return options;
}

// The face's other boundary from the same file (mm from the axis): the inner rotor's bore (the
// largest loop inside its outline) or the outer rotor's outside (the smallest loop around its
// working outline); nullopt if the file has none.
std::optional<double> face_radius_from(const std::vector<Profile>& loops, const Profile& profile, LoopRole role, Vec2 axis,
                                       double scale) {
  const Profile* other = nullptr;
  auto area = [](const Profile& p) { return std::abs(signed_area(p.points)); };
  for (const Profile& loop : loops) {
    // The picked loop itself (validated, so perhaps reordered) is not its own bore or rim.
    if (loop.points.size() < 3 || std::abs(area(loop) - area(profile)) <= 1e-9 * area(profile)) continue;
    const bool fits = role == LoopRole::rotor_outline ? contains(profile.points, loop.points[0]) : contains(loop.points, profile.points[0]);
    if (fits && (!other || (role == LoopRole::rotor_outline ? area(loop) > area(*other) : area(loop) < area(*other)))) other = &loop;
  }
  if (!other) return std::nullopt;
  double lo = 1e300, hi = 0;
  for (Vec2 p : other->points) lo = std::min(lo, norm(p - axis) * scale), hi = std::max(hi, norm(p - axis) * scale);
  return role == LoopRole::rotor_outline ? hi : lo;  // the film lies outside the bore, inside the rim
}

// Into the rotor's own frame: about its axis, in mm, turned by rotation_deg (or "auto": the
// deepest point of a tooth space on +x); what "auto" found goes to `found`.
void place_in_own_frame(const Section& s, Profile& profile, Vec2 axis, double scale, bool auto_axis, bool auto_rotation, int teeth,
                        std::vector<std::string>& found) {
  for (Vec2& p : profile.points) p = (p - axis) * scale;
  double rotation = 0;
  if (auto_rotation) {
    rotation = deepest_point_rotation_rad(profile.points, teeth);  // validated above: counter-clockwise
  } else {
    rotation = s.number("rotation_deg", 0.0, -360, 360) * std::numbers::pi / 180;
  }
  for (Vec2& p : profile.points) p = rotate(p, rotation);
  profile.file_frame = {axis, rotation, scale};
  if (auto_axis || auto_rotation)
    found.push_back(fmt::format("[{}] axis = [{:.6f}, {:.6f}], rotation_deg = {:.6f}", s.name(), axis.x, axis.y,
                                rotation * 180 / std::numbers::pi));
}

// The file read goes to c.cad_files, what "auto" found to c.found_placements, what the offset
// dropped to c.warnings.
Profile load_profile(const Section& s, LoopRole role, const fs::path& case_dir, Case& c, int teeth,
                     std::optional<double>* face_radius_mm = nullptr) {
  const bool rotor = teeth > 0;
  if (rotor)
    s.allow({"file", "units", "axis", "rotation_deg", "pick_point", "slice_z", "axis_direction", "offset_mm"});
  else
    s.allow({"file", "units", "axis", "rotation_deg", "pick_point", "slice_z", "axis_direction"});
  const fs::path file = case_dir / s.text("file", std::nullopt);
  const double scale = file_unit_scale(s, file, c);
  CadReadOptions options = read_options(s, file, scale);
  std::vector<std::string> found_by_reader;
  options.found = &found_by_reader;
  const bool auto_axis = rotor && is_auto(s, "axis"), auto_rotation = rotor && is_auto(s, "rotation_deg");
  c.cad_files.push_back(file);
  const std::vector<Profile> loops = read_cad_loops(file, options);
  for (const std::string& line : found_by_reader) c.found_placements.push_back(fmt::format("[{}] {}", s.name(), line));
  // Checked in the file's own coordinates, so that a self-intersection is named where the user
  // can find it in the CAD file.
  const std::string role_name = role == LoopRole::rotor_outline ? "inner rotor"
                                : role == LoopRole::rotor_working ? "outer rotor"
                                                                  : "port";
  Profile profile = validated(pick_loop(loops, role, point_of(s, "pick_point"), file.string()), role_name);
  const Vec2 axis = auto_axis ? area_centroid(profile.points) : point_of(s, "axis").value_or(Vec2{});
  if (face_radius_mm)
    if (const std::optional<double> r = face_radius_from(loops, profile, role, axis, scale)) *face_radius_mm = r;
  place_in_own_frame(s, profile, axis, scale, auto_axis, auto_rotation, teeth, c.found_placements);
  double extent = 0;
  for (Vec2 p : profile.points) extent = std::max(extent, norm(p));
  if (extent < 1.0 || extent > 2000.0) {
    const std::optional<LengthUnit> declared = is_dxf_file(file) ? dxf_declared_unit(file) : std::nullopt;
    throw InputError(fmt::format("{}: the profile reaches {:.6g} mm from its axis after converting "
                                 "with units = '{}'{}; that is not a plausible pump size (1 mm to 2 m): "
                                 "check 'units' and 'axis'",
                                 file.string(), extent, declared && !s.has("units") ? declared->name : s.text("units", "mm"),
                                 declared ? fmt::format(" (the file declares $INSUNITS = {}, {})", declared->code, declared->name)
                                          : std::string()));
  }
  profile.source = file.string();
  if (rotor) {
    const std::string what = role == LoopRole::rotor_outline ? "inner rotor" : "outer rotor";
    profile = tidy_rotor_outline(std::move(profile), what);  // a rigid motion and scale keep it valid
    const double offset_mm = s.number("offset_mm", 0.0, -0.2 * extent, 0.2 * extent);
    profile = with_material_offset(profile, offset_mm, role == LoopRole::rotor_working, what, &c.warnings);
  }
  return profile;
}

// [rotors.outer] pins = { count, radius_mm, circle_radius_mm, bore_radius_mm, resolution_mm }:
// a ring of cylindrical pins instead of an outline from a file.
Profile pin_ring(const Section& s, int outer_teeth, std::vector<std::string>& warnings) {
  s.allow({"pins", "offset_mm"});
  const Section pins = s.sub("pins", true);
  pins.allow({"count", "radius_mm", "circle_radius_mm", "bore_radius_mm", "resolution_mm"});
  const int count = pins.integer("count", std::nullopt, 4, 41);
  if (count != outer_teeth)
    pins.fail(pins.table().get("count"),
              fmt::format("'{}' = {}: the outer rotor needs inner_teeth + 1 = {} pins", pins.key("count"), count, outer_teeth));
  const double r = pins.number("radius_mm", std::nullopt, 0, 1e3, true);
  const double circle = pins.number("circle_radius_mm", std::nullopt, 0, 2e3, true);
  const double bore = pins.number("bore_radius_mm", circle, 0, 2e3, true);
  const double resolution = pins.number("resolution_mm", std::min(0.05, r / 20), 0, r, true);
  constexpr double most = caps::generated_outline_points;
  if (2 * 3.14159265358979 * (circle + r) / resolution > most)
    pins.fail(pins.table().get("resolution_mm"),
              fmt::format("'{}' = {} mm makes more than the {:.0f} points allowed per outline (docs/input-ranges.md)",
                          pins.key("resolution_mm"), resolution, most));
  Profile ring = pin_ring_outline(count, r, circle, bore, resolution);
  ring.source = fmt::format("[{}] ({} pins of radius {} mm on a {} mm circle, bore {} mm)", pins.name(), count, r,
                            circle, bore);
  return with_material_offset(ring, s.number("offset_mm", 0.0, -r / 2, r / 2), true, "outer rotor", &warnings);
}

std::string to_json(const toml::table& table) {
  std::ostringstream out;
  out << toml::json_formatter{table};
  return out.str();
}

}  // namespace

namespace {

// What one part of a case leaves for another: the bore and outside loops found in the CAD files
// (the faces' defaults) and a port timing to design the kidneys from.
struct CaseReading {
  std::optional<double> found_bore_mm, found_rim_mm;
  std::optional<PortTiming> designed_timing;
};

// [positions]: the outer-rotor displacements of a micro-motion table.
void read_positions(const Section& top, Case& c) {
  const Section positions = top.sub("positions", false);
  positions.allow({"outer_dx_mm", "outer_dy_mm"});
  if (!top.has("positions")) return;
  for (const char* key : {"outer_dx_mm", "outer_dy_mm"}) {
    std::vector<double> values = positions.numbers(key, -10, 10).value_or(std::vector<double>{});
    if (values.size() < 2)
      positions.fail(positions.table().get(key), fmt::format("'{}' needs at least two strictly increasing displacements (mm)", positions.key(key)));
    // Each position is a whole table (2.8 MB for G78 at 720 angles): 11 x 11 is 340 MB.
    if (values.size() > max_position_values)
      positions.fail(positions.table().get(key), fmt::format("'{}' has {} displacements: at most {} per axis (each "
                                                             "position is a whole table)",
                                                             positions.key(key), values.size(), max_position_values));
    for (std::size_t i = 1; i < values.size(); ++i)
      if (!(values[i] > values[i - 1]))
        positions.fail(positions.table().get(key), fmt::format("'{}' must be strictly increasing: {} follows {}", positions.key(key), values[i], values[i - 1]));
    (std::string(key) == "outer_dx_mm" ? c.outer_dx_mm : c.outer_dy_mm) = values;
  }
}

// The generator's e, R and r, as written or from a trochoid description (the same rotors): one of
// the two sets, whole.
void read_rotor_shape(const Section& g, GerotorParameters& p) {
  static constexpr const char* arc_keys[] = {"eccentricity_mm", "arc_centre_radius_mm", "arc_radius_mm"};
  static constexpr const char* trochoid_keys[] = {"rolling_circle_radius_mm", "curtate_ratio", "cutter_radius_mm"};
  const bool trochoid = std::any_of(std::begin(trochoid_keys), std::end(trochoid_keys), [&](const char* k) { return g.has(k); });
  if (!trochoid) {
    p.eccentricity_mm = g.number("eccentricity_mm", std::nullopt, 0, 1e3, true);
    p.arc_radius_mm = g.number("arc_radius_mm", std::nullopt, 0, 1e3, true);
    p.arc_centre_radius_mm = g.number("arc_centre_radius_mm", std::nullopt, 0, 1e4, true);
    return;
  }
  for (const char* k : arc_keys)
    if (g.has(k))
      g.fail(g.table().get(k), fmt::format("'{}' and the trochoid keys describe the same rotors twice: give either "
                                           "eccentricity_mm, arc_centre_radius_mm and arc_radius_mm, or "
                                           "rolling_circle_radius_mm, curtate_ratio and cutter_radius_mm",
                                           g.key(k)));
  TrochoidDescription t;
  t.rolling_circle_radius_mm = g.number("rolling_circle_radius_mm", std::nullopt, 0, 1e3, true);
  t.curtate_ratio = g.number("curtate_ratio", std::nullopt, 0, 1, true);
  t.cutter_radius_mm = g.number("cutter_radius_mm", std::nullopt, 0, 1e3, true);
  if (!(t.curtate_ratio < 1))
    g.fail(g.table().get("curtate_ratio"),
           fmt::format("'{}' = {}: expected below 1 (the tracing point inside the rolling circle; 1 gives the "
                       "epicycloid's cusps, more a looped curve)",
                       g.key("curtate_ratio"), t.curtate_ratio));
  t.apply_to(p);
}

// [generator]: the parametric rotors, and kidneys designed from a timing or the fixed ones.
void read_generator(const Section& top, const toml::table& root, const fs::path& path, Case& c, CaseReading& r) {
  PumpDesign& d = c.design;
  const Section g = top.sub("generator", true);
  g.allow({"inner_teeth", "eccentricity_mm", "arc_radius_mm", "arc_centre_radius_mm", "root_radius_mm",
           "width_mm", "tip_clearance_mm", "resolution_mm", "port_resolution_mm", "land_tdc_deg", "land_bdc_deg",
           "precompression_deg", "predecompression_deg", "min_land_width_mm", "inner_margin_mm", "outer_margin_mm",
           "grooves", "end_radius_mm", "kidneys", "root_fillet_mm", "tip_fillet_mm", "rolling_circle_radius_mm",
           "curtate_ratio", "cutter_radius_mm"});
  GerotorParameters p;
  p.inner_teeth = g.integer("inner_teeth", std::nullopt, int(ranges::inner_teeth.lo), int(ranges::inner_teeth.hi));
  read_rotor_shape(g, p);
  p.root_radius_mm = g.number("root_radius_mm", std::nullopt, 0, 1e4, true);
  p.width_mm = g.number("width_mm", std::nullopt, ranges::rotor_width_mm);
  // The same default as `gerosim-geom generate` (zero clearance makes rotors that touch).
  p.tip_clearance_mm = g.number("tip_clearance_mm", GerotorParameters{}.tip_clearance_mm, 0, 10);
  p.resolution_mm = g.number("resolution_mm", 0.1, 0, 10, true);
  p.root_fillet_mm = g.number("root_fillet_mm", 0.0, 0, 1e3);
  p.tip_fillet_mm = g.number("tip_fillet_mm", 0.0, 0, 1e3);
  // A point budget: the outer outline has about 2 pi R_root / resolution points.
  const double points = 2 * 3.14159265358979 * (p.arc_centre_radius_mm + p.arc_radius_mm) / p.resolution_mm;
  constexpr double most = caps::generated_outline_points;
  if (points > most)
    g.fail(g.table().get("resolution_mm"),
           fmt::format("'{}' = {} mm makes about {:.3g} points per outline, more than the {:.0f} allowed: expected "
                       "a spacing of at least {:.3g} mm (docs/input-ranges.md)",
                       g.key("resolution_mm"), p.resolution_mm, points, most, p.resolution_mm * points / most));
  // The generator's rules name parameters, not the file: said at the [generator] section.
  GerotorProfiles rotors;
  try {
    rotors = generate_rotors(p);
  } catch (const InputError& e) {
    if (!g.has("curtate_ratio")) g.fail(nullptr, e.what());
    // The rules speak of e, R and r: said in the trochoid's terms too.
    g.fail(nullptr, fmt::format("{} (the trochoid description gives arc_centre_radius_mm R = z_o r2 = {}, eccentricity_mm "
                                "e = K r2 = {}, arc_radius_mm r = cutter_radius_mm = {})",
                                e.what(), p.arc_centre_radius_mm, p.eccentricity_mm, p.arc_radius_mm));
  }
  GerotorParameters port_params = p;
  port_params.resolution_mm = g.number("port_resolution_mm", 2 * p.resolution_mm, 0, 10, true);
  // The kidneys are designed from the rotors (with the timing keys, or the designer's defaults),
  // so that every pump the generator accepts is timed to its own chambers; kidneys = "fixed"
  // keeps the fixed 20-160 / 200-340 deg kidneys, which cross-port or trap many pumps.
  const std::string kidneys = g.text("kidneys", "designed");
  if (kidneys != "designed" && kidneys != "fixed")
    g.fail(g.table().get("kidneys"), fmt::format("'{}' = '{}': expected \"designed\" or \"fixed\"", g.key("kidneys"), kidneys));
  if (kidneys == "designed") {
    r.designed_timing = read_port_timing(g, path);
    r.designed_timing->resolution_mm = port_params.resolution_mm;
  } else {
    for (const char* k : port_timing_keys)
      if (g.has(k))
        g.fail(g.table().get(k), fmt::format("'{}' is a timing of the port designer: it does not apply to kidneys = \"fixed\"",
                                             g.key(k)));
    PortParameters fixed;
    fixed.inner_margin_mm = g.number("inner_margin_mm", fixed.inner_margin_mm, 0, 100);
    fixed.outer_margin_mm = g.number("outer_margin_mm", fixed.outer_margin_mm, 0, 100);
    const PortProfiles ports = generate_ports(port_params, fixed);
    d.suction = ports.suction, d.delivery = ports.delivery;
  }
  d.inner = rotors.inner, d.outer = rotors.outer;
  d.inner_teeth = p.inner_teeth;
  d.width_mm = p.width_mm;
  d.placement.eccentricity_mm = p.eccentricity_mm;
  c.generator = p;
  if (top.has("rotors") || top.has("ports"))
    top.fail(root.get("generator"), "give either [generator] or [rotors] and [ports], not both");
}

// [rotors] and [ports]: CAD outlines (or a pin ring), kidneys from files or designed.
void read_rotors_and_ports(const Section& top, const Section& placement, const fs::path& path, Case& c, CaseReading& r) {
  PumpDesign& d = c.design;
  const fs::path dir = path.parent_path();
  const Section rotors = top.sub("rotors", true);
  rotors.allow({"inner_teeth", "width_mm", "inner", "outer"});
  d.inner_teeth = rotors.integer("inner_teeth", std::nullopt, int(ranges::inner_teeth.lo), int(ranges::inner_teeth.hi));
  d.width_mm = rotors.number("width_mm", std::nullopt, ranges::rotor_width_mm);
  d.inner = load_profile(rotors.sub("inner", true), LoopRole::rotor_outline, dir, c, d.inner_teeth, &r.found_bore_mm);
  const Section outer = rotors.sub("outer", true);
  if (outer.has("pins"))
    d.outer = pin_ring(outer, d.inner_teeth + 1, c.warnings);
  else
    d.outer = load_profile(outer, LoopRole::rotor_working, dir, c, d.inner_teeth + 1, &r.found_rim_mm);
  const Section ports = top.sub("ports", true);
  ports.allow({"suction", "delivery", "exact_booleans", "designed"});
  d.exact_port_booleans = ports.boolean("exact_booleans", false);
  if (ports.has("designed")) {
    if (ports.has("suction") || ports.has("delivery"))
      ports.fail(ports.table().get("designed"),
                 "give either [ports.designed] (kidneys from the rotors) or the suction and delivery files, not both");
    const Section designed = ports.sub("designed", true);
    designed.allow({"land_tdc_deg", "land_bdc_deg", "precompression_deg", "predecompression_deg", "min_land_width_mm",
                    "inner_margin_mm", "outer_margin_mm", "resolution_mm", "grooves", "end_radius_mm"});
    r.designed_timing = read_port_timing(designed, path);
    r.designed_timing->resolution_mm = designed.number("resolution_mm", 0.2, 1e-3, 10);
  } else {
    d.suction = load_profile(ports.sub("suction", true), LoopRole::port, dir, c, 0);
    d.delivery = load_profile(ports.sub("delivery", true), LoopRole::port, dir, c, 0);
  }
  d.placement.eccentricity_mm = placement.number("eccentricity_mm", std::nullopt, 0, 1e3, true);
}

// [placement]: offsets, relative rotation, the contact rotation and which rotor drives.
void read_placement(const Section& placement, PumpDesign& d) {
  if (placement.has("eccentricity_mm"))
    d.placement.eccentricity_mm = placement.number("eccentricity_mm", std::nullopt, 0, 1e3, true);
  d.placement.inner_offset_mm = point_of(placement, "inner_offset_mm").value_or(Vec2{});
  d.placement.outer_offset_mm = point_of(placement, "outer_offset_mm").value_or(Vec2{});
  d.placement.relative_rotation_deg = placement.number("relative_rotation_deg", 0.0, -360, 360);
  d.placement.contact_rotation = placement.boolean("contact_rotation", false);
  d.placement.contact_gap_mm = placement.number("contact_gap_mm", 1e-4, 0, 1, true);
  const std::string driving = placement.text("driving_rotor", "inner");
  if (driving != "inner" && driving != "outer")
    placement.fail(placement.table().get("driving_rotor"),
                   fmt::format("'placement.driving_rotor' = '{}': expected \"inner\" or \"outer\"", driving));
  d.placement.outer_drives = driving == "outer";
}

// Kidneys designed at the nominal placement: the plate belongs to the housing, not to a sample's
// errors.
void design_ports_of(const fs::path& path, const CaseReading& r, Case& c) {
  PumpDesign& d = c.design;
  if (!r.designed_timing) return;
  PortPlate plate;
  try {
    plate = design_port_plate(d, *r.designed_timing);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", path.string(), e.what()));
  } catch (const GeometryError& e) {
    throw GeometryError(fmt::format("{}: {}", path.string(), e.what()));
  }
  d = with_port_plate(d, plate);
  c.port_plate = plate;
  // What the designer changed from the asked timing (a widened land, a kidney side moved to reach
  // a seal) is said where the case is loaded.
  for (const std::string& note : plate.notes) c.warnings.push_back(fmt::format("{}: port plate: {}", path.string(), note));
}

// [faces]: bore and rim of the lateral films; by default the CAD files' own bore and outside loops.
void read_faces(const Section& top, const CaseReading& r, PumpDesign& d) {
  const Section faces = top.sub("faces", false);
  faces.allow({"bore_radius_mm", "rim_radius_mm", "cover", "cells_across", "angle_steps"});
  std::optional<double> bore = faces.has("bore_radius_mm") ? std::optional(faces.number("bore_radius_mm", std::nullopt, 0, 1e4))
                                                           : r.found_bore_mm;
  std::optional<double> rim = faces.has("rim_radius_mm") ? std::optional(faces.number("rim_radius_mm", std::nullopt, 0, 1e4, true))
                                                         : r.found_rim_mm;
  if (bore && rim) {
    FaceDesign f;
    f.bore_radius_mm = *bore, f.rim_radius_mm = *rim;
    const std::string cover = faces.text("cover", "flat");
    if (cover != "flat" && cover != "kidneys")
      faces.fail(faces.table().get("cover"), fmt::format("'{}' = '{}': expected \"flat\" or \"kidneys\"", faces.key("cover"), cover));
    f.cover_kidneys = cover == "kidneys";
    f.cells_across = faces.integer("cells_across", 100, 16, 600);  // 600: 360 000 cells, seconds per angle
    f.angle_steps = faces.integer("angle_steps", 4 * (d.inner_teeth + 1), 4, 4096);
    d.faces = f;
  } else if (top.has("faces")) {
    faces.fail(nullptr, fmt::format("[faces] needs {} (the CAD files hold no {} loop to take it from)",
                                    bore ? "rim_radius_mm" : "bore_radius_mm", bore ? "outside" : "bore"));
  }
}

}  // namespace

Case load_case(const fs::path& path) { return load_case(path, {}); }

Case load_case(const fs::path& path, const TomlOverrides& overrides) {
  toml::table root = parse_toml_file(path);
  apply_overrides(root, overrides);
  Case c;
  c.path = path;
  c.case_json = to_json(root);
  const Section top(root, "", path);
  top.allow({"name", "description", "rotors", "ports", "generator", "placement", "grid", "gaps", "positions", "faces"});
  c.name = top.text("name", path.stem().string());
  c.description = top.text("description", "");
  const Section placement = top.sub("placement", false);
  placement.allow({"eccentricity_mm", "inner_offset_mm", "outer_offset_mm", "relative_rotation_deg",
                   "contact_rotation", "contact_gap_mm", "driving_rotor"});
  const Section grid = top.sub("grid", false);
  grid.allow({"angle_steps"});
  c.angle_steps = grid.integer("angle_steps", 1440, 16, 100000);  // 100 000: about 0.13 GB of table
  read_positions(top, c);
  const Section gaps = top.sub("gaps", false);
  gaps.allow({"length_factor"});
  c.design.gap_length_factor = gaps.number("length_factor", 0.1, 0.0, 10.0, true);
  CaseReading r;
  if (top.has("generator"))
    read_generator(top, root, path, c, r);
  else
    read_rotors_and_ports(top, placement, path, c, r);
  read_placement(placement, c.design);
  design_ports_of(path, r, c);
  read_faces(top, r, c.design);
  return c;
}

std::string case_with_designed_ports(const Case& c, const PortTiming& timing, const fs::path& folder) {
  toml::table root = parse_toml_file(c.path);
  const fs::path case_dir = fs::absolute(c.path).parent_path();
  const fs::path out_dir = fs::absolute(folder);
  // CAD paths stay valid from the new case's folder.
  if (toml::table* rotors = root["rotors"].as_table())
    for (const char* which : {"inner", "outer"})
      if (toml::table* r = (*rotors)[which].as_table())
        if (auto file = (*r)["file"].value<std::string>())
          r->insert_or_assign("file", (case_dir / *file).lexically_normal().lexically_relative(out_dir).generic_string());
  toml::table keys;
  for (const PortTimingField& f : port_timing_fields()) keys.insert(f.key, timing.*f.value);
  if (!timing.grooves.empty()) {
    toml::array grooves;
    for (const GrooveSpec& g : timing.grooves) {
      toml::table t{{"port", g.port}, {"end", g.end}, {"shape", g.shape}, {"length_mm", g.length_mm}, {"width_mm", g.width_mm}};
      if (g.shape == "law") {
        toml::array law;
        for (double a : g.section_mm2) law.push_back(a);
        t.insert("section_mm2", law);
      } else {
        t.insert("depth_mm", g.depth_mm);
      }
      grooves.push_back(t);
    }
    keys.insert("grooves", grooves);
  }
  if (toml::table* g = root["generator"].as_table()) {
    for (auto&& [k, v] : keys) g->insert_or_assign(k, v);
  } else {
    toml::table ports;
    if (toml::table* old = root["ports"].as_table())
      if (auto exact = (*old)["exact_booleans"].value<bool>()) ports.insert("exact_booleans", *exact);
    keys.insert("resolution_mm", timing.resolution_mm);
    ports.insert("designed", keys);
    root.insert_or_assign("ports", ports);
  }
  std::ostringstream out;
  out << fmt::format("# {} with kidneys designed from the rotors (gerosim-geom ports; docs/port-plate.md).\n"
                     "# Written from {}; its comments are not carried over.\n",
                     c.name, c.path.filename().string())
      << root << "\n";
  return out.str();
}

}  // namespace gerosim::geometry
