#include "gerosim/stackup/study.hpp"

#include <boost/math/distributions/normal.hpp>
#include <boost/random/mersenne_twister.hpp>
#include <boost/random/seed_seq.hpp>
#include <boost/random/uniform_01.hpp>
#include <boost/random/uniform_int_distribution.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "gerosim/core/sha256.hpp"
#include "gerosim/core/toml_section.hpp"

namespace gerosim::stackup {

namespace {

const std::map<std::string, ParameterKind>& parameter_kinds() {
  static const std::map<std::string, ParameterKind> kinds = {
      {"inner_profile_offset_mm", ParameterKind::inner_profile_offset_mm},
      {"outer_profile_offset_mm", ParameterKind::outer_profile_offset_mm},
      {"eccentricity_mm", ParameterKind::eccentricity_mm},
      {"outer_dx_mm", ParameterKind::outer_dx_mm},
      {"outer_dy_mm", ParameterKind::outer_dy_mm},
      {"inner_dx_mm", ParameterKind::inner_dx_mm},
      {"inner_dy_mm", ParameterKind::inner_dy_mm},
      {"relative_rotation_deg", ParameterKind::relative_rotation_deg},
      {"lateral_gap_um", ParameterKind::lateral_gap_um},
      {"temperature_C", ParameterKind::temperature_C},
  };
  return kinds;
}

const std::vector<std::string> generator_fields = {"eccentricity_mm", "arc_radius_mm", "arc_centre_radius_mm",
                                                   "root_radius_mm", "width_mm", "tip_clearance_mm"};

const std::vector<std::string> port_fields = {"land_tdc_deg", "land_bdc_deg", "precompression_deg",
                                              "predecompression_deg", "min_land_width_mm"};

// Outputs that describe the geometry alone (one value per sample, not per operating point).
const std::vector<std::string> geometric_outputs = {"displacement_cm3_per_rev", "min_tip_gap_um", "max_tip_gap_um",
                                                    "cross_connected_deg"};
const std::vector<std::string> point_outputs = {
    "delivery_flow_lpm",  "theoretical_flow_lpm", "leakage_flow_lpm",        "lateral_leakage_lpm",
    "volumetric_efficiency", "ripple_pp_bar",     "flow_ripple_pp_lpm",       "min_chamber_pressure_bar",
    "max_chamber_pressure_bar", "max_gas_fraction", "cavitating_share", "shaft_torque_Nm", "hydromechanical_efficiency", "total_efficiency",
    "delivery_pressure_bar", "hydraulic_torque_Nm", "shaft_bearing_load_max_N",
    "min_film_thickness_um"};

double generator_value(const geometry::GerotorParameters& g, const std::string& field) {
  if (field == "eccentricity_mm") return g.eccentricity_mm;
  if (field == "arc_radius_mm") return g.arc_radius_mm;
  if (field == "arc_centre_radius_mm") return g.arc_centre_radius_mm;
  if (field == "root_radius_mm") return g.root_radius_mm;
  if (field == "width_mm") return g.width_mm;
  return g.tip_clearance_mm;
}

double nominal_value(const Parameter& p, const Study& s) {
  const geometry::Placement& placement = s.base_case.design.placement;
  switch (p.kind) {
    case ParameterKind::inner_profile_offset_mm:
    case ParameterKind::outer_profile_offset_mm: return 0;
    case ParameterKind::eccentricity_mm: return placement.eccentricity_mm;
    case ParameterKind::outer_dx_mm: return placement.outer_offset_mm.x;
    case ParameterKind::outer_dy_mm: return placement.outer_offset_mm.y;
    case ParameterKind::inner_dx_mm: return placement.inner_offset_mm.x;
    case ParameterKind::inner_dy_mm: return placement.inner_offset_mm.y;
    case ParameterKind::relative_rotation_deg: return placement.relative_rotation_deg;
    case ParameterKind::lateral_gap_um:
      return s.base_operating.model.lateral == solver::ModelParameters::Lateral::slot
                 ? s.base_operating.model.lateral_gap_height_m * 1e6
                 : 0.5 * (s.base_operating.model.film_port_side_m + s.base_operating.model.film_cover_side_m) * 1e6;
    case ParameterKind::temperature_C: return s.base_operating.model.fluid.temperature_C;
    case ParameterKind::generator: return generator_value(*s.base_case.generator, p.generator_field);
    case ParameterKind::port_timing: return port_timing_value(s.base_case.port_plate->timing, p.port_field);
  }
  return 0;
}

Distribution read_distribution(const Section& section) {
  Distribution d;
  const std::string kind = section.text("distribution", "normal");
  d.mean_shift = section.number("mean_shift", 0.0);
  const double k_sigma = section.number("k_sigma", 3.0, 0, 10, true);
  auto sigma = [&]() {
    if (section.has("sigma") && section.has("tolerance"))
      section.fail(section.table().get("tolerance"), "give sigma or tolerance (at k_sigma), not both");
    if (section.has("sigma")) return section.number("sigma", std::nullopt, 0, 1e6, true);
    return section.number("tolerance", std::nullopt, 0, 1e6, true) / k_sigma;
  };
  if (kind == "normal") {
    d.kind = DistributionKind::normal;
    d.sigma = sigma();
    d.low = -k_sigma * d.sigma, d.high = k_sigma * d.sigma;
  } else if (kind == "uniform") {
    d.kind = DistributionKind::uniform;
    d.half_width = section.number("tolerance", std::nullopt, 0, 1e6, true);
    d.low = -d.half_width, d.high = d.half_width;
  } else if (kind == "truncated_normal") {
    d.kind = DistributionKind::truncated_normal;
    d.sigma = section.number("sigma", std::nullopt, 0, 1e6, true);
    d.half_width = section.number("tolerance", std::nullopt, 0, 1e6, true);
    d.low = -d.half_width, d.high = d.half_width;
  } else {
    section.fail(section.table().get("distribution"),
                 fmt::format("distribution '{}' is not known: expected \"normal\", \"uniform\" or \"truncated_normal\"", kind));
  }
  d.low += d.mean_shift, d.high += d.mean_shift;
  return d;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// The tables of an array of tables [[key]], each as a Section named key[i].
template <class Body>
void for_each_table(const Section& top, const fs::path& file, const char* key, bool required, Body body) {
  const toml::node* node = top.table().get(key);
  if (!node) {
    if (required) top.fail(nullptr, fmt::format("missing [[{}]]: the study needs at least one", key));
    return;
  }
  const toml::array* array = node->as_array();
  if (!array || array->empty()) top.fail(node, fmt::format("'{}' must be a non-empty array of tables [[{}]]", key, key));
  int i = 0;
  for (const toml::node& item : *array) {
    if (!item.is_table()) top.fail(&item, fmt::format("'{}' must hold tables [[{}]]", key, key));
    body(Section(*item.as_table(), fmt::format("{}[{}]", key, i++), file), &item);
  }
}

// A timing value of a designed plate by its study name: "land_bdc_deg" and the like, or
// "groove<i>.<length_mm|width_mm|depth_mm>" of its grooves; nullptr for any other name.
template <class Timing>  // PortTiming or const PortTiming: a pointer of the same constness
auto timing_field(Timing& t, const std::string& field) -> decltype(&t.land_tdc_deg) {
  for (const geometry::PortTimingField& f : geometry::port_timing_fields())
    if (field == f.key) return &(t.*f.value);
  if (field.rfind("groove", 0) != 0) return nullptr;
  const std::size_t dot = field.find('.');
  if (dot == std::string::npos || dot == 6) return nullptr;
  const std::string index = field.substr(6, dot - 6), key = field.substr(dot + 1);
  if (index.find_first_not_of("0123456789") != std::string::npos || index.size() > 3) return nullptr;
  const std::size_t i = std::stoul(index);
  if (i >= t.grooves.size()) return nullptr;
  if (key == "length_mm") return &t.grooves[i].length_mm;
  if (key == "width_mm") return &t.grooves[i].width_mm;
  if (key == "depth_mm") return &t.grooves[i].depth_mm;
  return nullptr;
}

// The field must exist: load_study admits only names it finds.
template <class Timing>
auto existing_timing_field(Timing& t, const std::string& field) {
  const auto value = timing_field(t, field);
  if (!value) throw std::logic_error("no port timing value '" + field + "'");
  return value;
}

}  // namespace

double port_timing_value(const geometry::PortTiming& t, const std::string& field) { return *existing_timing_field(t, field); }

void set_port_timing_value(geometry::PortTiming& t, const std::string& field, double value) {
  *existing_timing_field(t, field) = value;
}

double Distribution::quantile(double u) const {
  static const boost::math::normal standard;
  switch (kind) {
    case DistributionKind::normal: return mean_shift + sigma * boost::math::quantile(standard, u);
    case DistributionKind::uniform: return mean_shift + (2 * u - 1) * half_width;
    case DistributionKind::truncated_normal: {
      const double lo = boost::math::cdf(standard, -half_width / sigma), hi = boost::math::cdf(standard, half_width / sigma);
      return mean_shift + sigma * boost::math::quantile(standard, lo + u * (hi - lo));
    }
  }
  return 0;
}

const std::vector<std::string>& known_parameter_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& [name, kind] : parameter_kinds()) out.push_back(name);
    for (const auto& field : generator_fields) out.push_back("generator." + field);
    for (const auto& field : port_fields) out.push_back("ports." + field);
    out.push_back("ports.groove<i>.{length_mm,width_mm,depth_mm}");
    return out;
  }();
  return names;
}

const std::vector<std::string>& known_output_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out = geometric_outputs;
    out.insert(out.end(), point_outputs.begin(), point_outputs.end());
    return out;
  }();
  return names;
}

std::vector<std::string> Study::output_columns() const {
  std::vector<std::string> columns;
  for (const OutputSpec& o : outputs)
    if (!o.per_point) columns.push_back(o.name);
  for (const LabelledPoint& p : points)
    for (const OutputSpec& o : outputs)
      if (o.per_point) columns.push_back(o.name + "@" + p.label);
  return columns;
}

std::vector<const OutputSpec*> Study::output_column_specs() const {
  std::vector<const OutputSpec*> specs;
  for (const OutputSpec& o : outputs)
    if (!o.per_point) specs.push_back(&o);
  for (std::size_t i = 0; i < points.size(); ++i)
    for (const OutputSpec& o : outputs)
      if (o.per_point) specs.push_back(&o);
  return specs;
}

namespace {

// [fluid] iso_vg: the oil grade that temperature samples re-evaluate.
void read_fluid_grade(const Section& top, Study& s) {
  const Section fluid = top.sub("fluid", false);
  fluid.allow({"iso_vg"});
  if (fluid.has("iso_vg")) {
    s.iso_vg_grade = fluid.integer("iso_vg", std::nullopt, 32, 68);
    if (*s.iso_vg_grade != 32 && *s.iso_vg_grade != 46 && *s.iso_vg_grade != 68)
      fluid.fail(fluid.table().get("iso_vg"),
                 fmt::format("'{}' = {} is not a grade gerosim knows: expected 32, 46 or 68", fluid.key("iso_vg"), *s.iso_vg_grade));
  }
}

// [optimisation]: an NLopt derivative-free local method over the port timing.
void read_optimisation(const Section& top, Study& s) {
  const Section o = top.sub("optimisation", true);
  o.allow({"algorithm", "evaluations", "relative_tolerance", "angle_steps"});
  OptimisationPlan plan;
  plan.algorithm = o.text("algorithm", plan.algorithm);
  if (plan.algorithm != "bobyqa" && plan.algorithm != "cobyla" && plan.algorithm != "neldermead" && plan.algorithm != "sbplx")
    o.fail(o.table().get("algorithm"), fmt::format("algorithm '{}' is not known: expected \"bobyqa\", \"cobyla\", "
                                                   "\"neldermead\" or \"sbplx\" (NLopt's derivative-free local methods)",
                                                   plan.algorithm));
  plan.evaluations = o.integer("evaluations", plan.evaluations, 2, 100000);
  plan.relative_tolerance = o.number("relative_tolerance", plan.relative_tolerance, 0, 1);
  s.angle_steps = o.integer("angle_steps", s.base_case.angle_steps, 16, 100000);
  s.samples = plan.evaluations;
  s.optimisation = plan;
}

// [sampling]: Monte Carlo, Latin hypercube or one at a time; seed, angle steps, tables kept.
void read_sampling(const Section& top, Study& s) {
  const Section sampling = top.sub("sampling", true);
  sampling.allow({"method", "samples", "seed", "angle_steps", "write_tables"});
  const std::string method = sampling.text("method", std::nullopt);
  if (method == "monte_carlo") s.method = SamplingMethod::monte_carlo;
  else if (method == "latin_hypercube") s.method = SamplingMethod::latin_hypercube;
  else if (method == "one_at_a_time") s.method = SamplingMethod::one_at_a_time;
  else sampling.fail(sampling.table().get("method"),
                     fmt::format("method '{}' is not known: expected \"monte_carlo\", \"latin_hypercube\" or \"one_at_a_time\"", method));
  if (s.method != SamplingMethod::one_at_a_time) s.samples = sampling.integer("samples", std::nullopt, 1, 10'000'000);
  else if (sampling.has("samples")) sampling.fail(sampling.table().get("samples"), "one_at_a_time takes no 'samples': it runs 1 + 2 x parameters");
  const toml::node* seed = sampling.table().get("seed");
  if (seed && (!seed->is_integer() || *seed->value<int64_t>() < 0)) sampling.fail(seed, "'sampling.seed' must be a non-negative integer");
  s.seed = seed ? static_cast<std::uint64_t>(*seed->value<int64_t>()) : 1;
  s.angle_steps = sampling.integer("angle_steps", s.base_case.angle_steps, 16, 100000);
  s.write_tables = sampling.boolean("write_tables", false);
}

// One [[points]] table: an operating point of the base file with its speed and load replaced.
void read_point(const Section& p, Study& s) {
  p.allow({"label", "speed_rpm", "delivery_pressure_bar", "load_orifice_mm2"});
  LabelledPoint lp{"", s.base_operating.point};
  lp.point.speed_rpm = p.number("speed_rpm", lp.point.speed_rpm, ranges::speed_rpm);
  if (p.has("delivery_pressure_bar") && p.has("load_orifice_mm2"))
    p.fail(p.table().get("load_orifice_mm2"), "give delivery_pressure_bar or load_orifice_mm2, not both");
  if (p.has("delivery_pressure_bar")) {
    lp.point.delivery_pressure_Pa_abs = (1 + p.number("delivery_pressure_bar", std::nullopt, ranges::pressure_bar)) * 1e5;
    lp.point.load_orifice_area_m2.reset();
  }
  if (p.has("load_orifice_mm2")) {
    lp.point.load_orifice_area_m2 = p.number("load_orifice_mm2", std::nullopt, ranges::orifice_mm2) * 1e-6;
    lp.point.delivery_pressure_Pa_abs.reset();
  }
  const std::string delivery = lp.point.delivery_pressure_Pa_abs
                                   ? fmt::format("{:g}bar", *lp.point.delivery_pressure_Pa_abs / 1e5 - 1)
                                   : fmt::format("{:g}mm2", *lp.point.load_orifice_area_m2 * 1e6);
  lp.label = p.text("label", fmt::format("{:g}rpm_{}", lp.point.speed_rpm, delivery));
  if (lp.label.empty() || lp.label.find_first_of(",@\" \n") != std::string::npos)
    p.fail(p.table().get("label"), fmt::format("label '{}' must be non-empty without commas, quotes, '@' or spaces", lp.label));
  for (const LabelledPoint& other : s.points)
    if (other.label == lp.label) p.fail(p.table().get("label"), fmt::format("two points are labelled '{}'", lp.label));
  s.points.push_back(lp);
}

// One [[parameters]] table: a known input (geometry, placement, film, generator or port timing
// field), its nominal value, and its distribution or its optimisation bounds.
void read_parameter(const Section& p, const toml::node* node, const fs::path& case_path, Study& s) {
  if (s.optimisation) p.allow({"name", "lower", "upper", "start"});
  else p.allow({"name", "distribution", "sigma", "tolerance", "k_sigma", "mean_shift"});
  Parameter parameter;
  parameter.name = p.text("name", std::nullopt);
  const auto found = parameter_kinds().find(parameter.name);
  if (found != parameter_kinds().end()) {
    parameter.kind = found->second;
  } else if (parameter.name.rfind("ports.", 0) == 0 &&
             (std::count(port_fields.begin(), port_fields.end(), parameter.name.substr(6)) ||
              parameter.name.rfind("ports.groove", 0) == 0)) {
    if (!s.base_case.port_plate)
      p.fail(p.table().get("name"), fmt::format("'{}' needs a base case whose kidneys are designed ([ports.designed] or "
                                                "timing keys in [generator] of {}; gerosim-geom ports writes one)",
                                                parameter.name, case_path.string()));
    parameter.kind = ParameterKind::port_timing;
    parameter.port_field = parameter.name.substr(6);
    const geometry::PortTiming& probe = s.base_case.port_plate->timing;
    if (parameter.port_field.rfind("groove", 0) == 0 && !timing_field(probe, parameter.port_field))
      p.fail(p.table().get("name"), fmt::format("'{}' names no groove of the base case: expected ports.groove<i>.length_mm, "
                                                "width_mm or depth_mm with i from 0 to {} (its [[ports.designed.grooves]])",
                                                parameter.name, static_cast<int>(probe.grooves.size()) - 1));
  } else if (parameter.name.rfind("generator.", 0) == 0 &&
             std::count(generator_fields.begin(), generator_fields.end(), parameter.name.substr(10))) {
    if (!s.base_case.generator)
      p.fail(p.table().get("name"), fmt::format("'{}' needs a parametric base case ([generator] in {})", parameter.name, case_path.string()));
    parameter.kind = ParameterKind::generator;
    parameter.generator_field = parameter.name.substr(10);
  } else {
    p.fail(p.table().get("name"), fmt::format("parameter '{}' is not known: expected one of {}", parameter.name, join(known_parameter_names())));
  }
  if (parameter.kind == ParameterKind::temperature_C && !s.iso_vg_grade)
    p.fail(p.table().get("name"), "temperature_C needs the oil grade: add [fluid] iso_vg = 32, 46 or 68 to the study");
  for (const Parameter& other : s.parameters)
    if (other.name == parameter.name) p.fail(node, fmt::format("parameter '{}' is given twice", parameter.name));
  parameter.nominal = nominal_value(parameter, s);
  if (s.optimisation) {
    parameter.lower = p.number("lower", std::nullopt);
    parameter.upper = p.number("upper", std::nullopt);
    if (!(parameter.upper > parameter.lower))
      p.fail(p.table().get("upper"), fmt::format("upper = {} must be above lower = {}", parameter.upper, parameter.lower));
    if (p.has("start")) parameter.nominal = p.number("start", std::nullopt);
    if (!(parameter.nominal >= parameter.lower && parameter.nominal <= parameter.upper))
      p.fail(p.table().get(p.has("start") ? "start" : "lower"),
             fmt::format("the start value {} of '{}' (the base case's unless 'start' is given) is outside [{}, {}]",
                         parameter.nominal, parameter.name, parameter.lower, parameter.upper));
  } else {
    parameter.distribution = read_distribution(p);
  }
  s.parameters.push_back(parameter);
}

// One [[outputs]] table: a summary key (per point, or geometric), its spec limits and weight.
void read_output(const Section& o, const toml::node* node, const fs::path& operating_path, Study& s) {
  if (s.optimisation) o.allow({"name", "lower", "upper", "weight"});
  else o.allow({"name", "lower", "upper"});
  OutputSpec spec;
  spec.name = o.text("name", std::nullopt);
  // Names before 0.2, when they differed from the summaries' keys: read for one more version.
  static const std::pair<const char*, const char*> renamed[] = {{"displacement_cm3", "displacement_cm3_per_rev"},
                                                                {"delivery_pressure_mean_bar", "delivery_pressure_bar"}};
  for (auto [old_name, new_name] : renamed)
    if (spec.name == old_name) spec.name = new_name;
  if (std::count(geometric_outputs.begin(), geometric_outputs.end(), spec.name)) spec.per_point = false;
  else if (!std::count(point_outputs.begin(), point_outputs.end(), spec.name))
    o.fail(o.table().get("name"), fmt::format("output '{}' is not known: expected one of {}", spec.name, join(known_output_names())));
  if (o.has("lower")) spec.lower = o.number("lower", std::nullopt);
  if (o.has("upper")) spec.upper = o.number("upper", std::nullopt);
  spec.weight = o.number("weight", 0.0, -1e12, 1e12);
  if (spec.name == "min_film_thickness_um" && !s.base_operating.model.bearing)
    o.fail(o.table().get("name"), fmt::format("min_film_thickness_um needs the journal bearing: add [bearing] to {}", operating_path.string()));
  if (spec.lower && spec.upper && *spec.lower >= *spec.upper)
    o.fail(o.table().get("upper"), fmt::format("upper = {} must be above lower = {}", *spec.upper, *spec.lower));
  for (const OutputSpec& other : s.outputs)
    if (other.name == spec.name) o.fail(node, fmt::format("output '{}' is given twice", spec.name));
  s.outputs.push_back(spec);
}

}  // namespace

Study load_study(const fs::path& path) {
  const toml::table root = parse_toml_file(path);
  Study s;
  s.path = path;
  const Section top(root, "", path);
  top.allow({"name", "description", "case", "operating", "fluid", "sampling", "optimisation", "points", "parameters",
             "outputs"});
  s.name = top.text("name", path.stem().string());
  const fs::path dir = path.parent_path();
  const fs::path case_path = dir / top.text("case", std::nullopt);
  const fs::path operating_path = dir / top.text("operating", std::nullopt);
  // Missing or broken files are named as the study's, so the user knows which key to fix.
  try {
    s.base_case = geometry::load_case(case_path);
    s.base_operating = solver::load_solver_case(operating_path);
  } catch (const IoError& e) {
    throw IoError(fmt::format("{}: the study's 'case' or 'operating' file: {}", path.string(), e.what()));
  }
  read_fluid_grade(top, s);
  if (top.has("sampling") == top.has("optimisation"))
    top.fail(nullptr, "give [sampling] (a tolerance stack-up) or [optimisation] (a port-timing optimisation), one of them");
  if (top.has("optimisation")) read_optimisation(top, s);
  else read_sampling(top, s);
  for_each_table(top, path, "points", false, [&](const Section& p, const toml::node*) { read_point(p, s); });
  if (s.points.empty()) {
    const solver::OperatingPoint& b = s.base_operating.point;
    s.points.push_back({b.delivery_pressure_Pa_abs ? fmt::format("{:g}rpm_{:g}bar", b.speed_rpm, *b.delivery_pressure_Pa_abs / 1e5 - 1)
                                               : fmt::format("{:g}rpm_{:g}mm2", b.speed_rpm, *b.load_orifice_area_m2 * 1e6),
                        b});
  }
  for_each_table(top, path, "parameters", true,
                 [&](const Section& p, const toml::node* node) { read_parameter(p, node, case_path, s); });
  if (s.method == SamplingMethod::one_at_a_time) s.samples = 1 + 2 * static_cast<int>(s.parameters.size());
  for_each_table(top, path, "outputs", true,
                 [&](const Section& o, const toml::node* node) { read_output(o, node, operating_path, s); });
  if (s.optimisation) {
    if (std::none_of(s.outputs.begin(), s.outputs.end(), [](const OutputSpec& o) { return o.weight != 0; }))
      top.fail(top.table().get("outputs"), "an optimisation needs an objective: give at least one [[outputs]] a non-zero weight");
    // The constraint of every port optimisation: no chamber open to both ports.
    if (std::none_of(s.outputs.begin(), s.outputs.end(), [](const OutputSpec& o) { return o.name == "cross_connected_deg"; }))
      s.outputs.push_back({"cross_connected_deg", false, std::nullopt, std::nullopt, 0});
  }
  // The hash that a resumed run must match: the study and everything it reads.
  std::string digests = sha256_file(path) + sha256_file(case_path) + sha256_file(operating_path);
  for (const fs::path& cad : s.base_case.cad_files) digests += sha256_file(cad);
  s.sha256 = sha256_text(digests);
  return s;
}

namespace {

// Engine for one (study seed, stream, index) triple: Boost's seed_seq is the standard's
// algorithm, so the numbers are the same on every platform and compiler.
boost::random::mt19937_64 engine(std::uint64_t seed, std::uint32_t stream, std::uint64_t index) {
  boost::random::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32), stream,
                                   static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(index >> 32)};
  return boost::random::mt19937_64(sequence);
}

// Uniform in the open interval (0, 1) with 53 random bits: quantiles stay finite.
double open_uniform(boost::random::mt19937_64& e) { return ((e() >> 11) + 0.5) * 0x1.0p-53; }

}  // namespace

Sampler::Sampler(const Study& study) : study_(study) {
  if (study.method != SamplingMethod::latin_hypercube) return;
  for (std::size_t j = 0; j < study.parameters.size(); ++j) {
    std::vector<int> strata(static_cast<std::size_t>(study.samples));
    for (int i = 0; i < study.samples; ++i) strata[static_cast<std::size_t>(i)] = i;
    auto e = engine(study.seed, 1, j);
    for (int i = study.samples - 1; i > 0; --i)  // Fisher-Yates with Boost's portable integers
      std::swap(strata[static_cast<std::size_t>(i)],
                strata[static_cast<std::size_t>(boost::random::uniform_int_distribution<int>(0, i)(e))]);
    strata_.push_back(std::move(strata));
  }
}

std::vector<double> Sampler::values(int index) const {
  const std::size_t count = study_.parameters.size();
  std::vector<double> values(count);
  for (std::size_t j = 0; j < count; ++j) values[j] = study_.parameters[j].nominal;
  if (study_.method == SamplingMethod::one_at_a_time) {
    if (index > 0) {
      const std::size_t j = static_cast<std::size_t>(index - 1) / 2;
      const Distribution& d = study_.parameters[j].distribution;
      values[j] += (index % 2 == 1) ? d.low : d.high;
    }
    return values;
  }
  auto e = engine(study_.seed, 0, static_cast<std::uint64_t>(index));
  for (std::size_t j = 0; j < count; ++j) {
    double u = open_uniform(e);
    if (study_.method == SamplingMethod::latin_hypercube)
      u = (strata_[j][static_cast<std::size_t>(index)] + u) / study_.samples;
    values[j] += study_.parameters[j].distribution.quantile(u);
  }
  return values;
}

}  // namespace gerosim::stackup
