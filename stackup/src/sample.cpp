#include "gerosim/stackup/sample.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "gerosim/core/error.hpp"
#include "gerosim/geometry/port_plate.hpp"
#include "gerosim/geometry/table_build.hpp"
#include "gerosim/table/table.hpp"

namespace gerosim::stackup {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void set_generator_value(geometry::GerotorParameters& g, const std::string& field, double value) {
  if (field == "eccentricity_mm") g.eccentricity_mm = value;
  else if (field == "arc_radius_mm") g.arc_radius_mm = value;
  else if (field == "arc_centre_radius_mm") g.arc_centre_radius_mm = value;
  else if (field == "root_radius_mm") g.root_radius_mm = value;
  else if (field == "width_mm") g.width_mm = value;
  else g.tip_clearance_mm = value;
}

}  // namespace

const char* to_string(SampleStatus status) {
  switch (status) {
    case SampleStatus::ok: return "ok";
    case SampleStatus::invalid_geometry: return "invalid_geometry";
    case SampleStatus::failed: return "failed";
  }
  return "?";
}

SampleStatus sample_status_from_string(const std::string& text) {
  for (SampleStatus s : {SampleStatus::ok, SampleStatus::invalid_geometry, SampleStatus::failed})
    if (text == to_string(s)) return s;
  throw InputError(fmt::format("sample status '{}' is not known: expected ok, invalid_geometry or failed", text));
}

SampleDesign perturbed_sample_design(const Study& study, const std::vector<double>& values) {
  SampleDesign sample{study.base_case.design, study.base_case.port_plate};
  geometry::PumpDesign& design = sample.design;
  geometry::Placement& placement = design.placement;
  std::optional<geometry::GerotorParameters> generator = study.base_case.generator;
  bool regenerate = false, redesign_ports = false;
  std::optional<geometry::PortTiming> timing;
  if (study.base_case.port_plate) timing = study.base_case.port_plate->timing;
  double inner_offset = 0, outer_offset = 0;
  for (std::size_t j = 0; j < study.parameters.size(); ++j) {
    const Parameter& p = study.parameters[j];
    const double v = values.at(j);
    switch (p.kind) {
      case ParameterKind::inner_profile_offset_mm: inner_offset = v; break;
      case ParameterKind::outer_profile_offset_mm: outer_offset = v; break;
      case ParameterKind::eccentricity_mm: placement.eccentricity_mm = v; break;
      case ParameterKind::outer_dx_mm: placement.outer_offset_mm.x = v; break;
      case ParameterKind::outer_dy_mm: placement.outer_offset_mm.y = v; break;
      case ParameterKind::inner_dx_mm: placement.inner_offset_mm.x = v; break;
      case ParameterKind::inner_dy_mm: placement.inner_offset_mm.y = v; break;
      case ParameterKind::relative_rotation_deg: placement.relative_rotation_deg = v; break;
      case ParameterKind::generator:
        set_generator_value(*generator, p.generator_field, v);
        regenerate = true;
        break;
      case ParameterKind::port_timing:
        set_port_timing_value(*timing, p.port_field, v);
        redesign_ports = true;
        break;
      case ParameterKind::lateral_gap_um:
      case ParameterKind::temperature_C: break;  // the model's, not the design's
    }
  }
  if (regenerate) {
    generator->check();
    const geometry::GerotorProfiles rotors = geometry::generate_rotors(*generator);
    design.inner = rotors.inner, design.outer = rotors.outer;
    design.width_mm = generator->width_mm;
    redesign_ports = redesign_ports || timing.has_value();  // designed kidneys follow the rotors they are designed for
  }
  // The plate belongs to the housing: designed on the rotors as drawn, before the profile errors.
  if (redesign_ports)
    design = geometry::with_port_plate(design, sample.port_plate.emplace(geometry::design_port_plate(design, *timing)));
  // More material on either rotor closes the clearance: the inner outline grows outward, the
  // outer rotor's working outline (the pocket boundary) moves inward.
  design.inner = geometry::with_material_offset(design.inner, inner_offset, false, "inner rotor");
  design.outer = geometry::with_material_offset(design.outer, outer_offset, true, "outer rotor");
  return sample;
}

geometry::PumpDesign perturbed_design(const Study& study, const std::vector<double>& values) {
  return perturbed_sample_design(study, values).design;
}

solver::ModelParameters perturbed_model(const Study& study, const std::vector<double>& values) {
  solver::ModelParameters model = study.base_operating.model;
  for (std::size_t j = 0; j < study.parameters.size(); ++j) {
    const Parameter& p = study.parameters[j];
    if (p.kind == ParameterKind::lateral_gap_um) {
      if (values.at(j) < 0) throw InputError(fmt::format("lateral_gap_um = {} is negative", values[j]));
      if (model.lateral == solver::ModelParameters::Lateral::slot) {
        model.lateral_gap_height_m = values[j] * 1e-6;
      } else {  // the films' mean height: both sides scaled together (their sum is the axial play)
        const double mean = 0.5 * (model.film_port_side_m + model.film_cover_side_m);
        const double scale = mean > 0 ? values[j] * 1e-6 / mean : 0.0;
        model.film_port_side_m = mean > 0 ? model.film_port_side_m * scale : values[j] * 1e-6;
        model.film_cover_side_m = mean > 0 ? model.film_cover_side_m * scale : values[j] * 1e-6;
      }
    } else if (p.kind == ParameterKind::temperature_C) {
      const solver::FluidProperties base = model.fluid;
      model.fluid = solver::iso_vg_oil(*study.iso_vg_grade, values.at(j));
      // The temperature sets viscosity and density; the rest stays as the operating file says.
      model.fluid.bulk_modulus_Pa = base.bulk_modulus_Pa;
      model.fluid.air_fraction = base.air_fraction;
      model.fluid.polytropic_exponent = base.polytropic_exponent;
      model.fluid.saturation_pressure_Pa = base.saturation_pressure_Pa;
      model.fluid.cavitation_bulk_modulus_Pa = base.cavitation_bulk_modulus_Pa;
      model.fluid.cavitation_width_Pa = base.cavitation_width_Pa;
    }
  }
  model.check();
  return model;
}

std::shared_ptr<const geometry::FilmOrders> nominal_film_orders(const Study& study) {
  if (!study.base_case.design.faces) return {};
  auto orders = std::make_shared<geometry::FilmOrders>();
  try {
    geometry::BuildOptions o{study.angle_steps, 0, {}};
    o.film_orders_out = orders.get();
    geometry::build_table(geometry::Pump(study.base_case.design), o);
  } catch (const std::exception&) {  // the samples report what is wrong with the design
    return {};
  }
  return orders;
}

namespace {

// A sample's outputs by column name (the study's output_columns()).
class Outputs {
public:
  Outputs(const Study& study, std::vector<double>& values) : columns_(study.output_columns()), values_(values) {
    values_.assign(columns_.size(), std::numeric_limits<double>::quiet_NaN());
  }
  bool wants(const std::string& name) const { return std::find(columns_.begin(), columns_.end(), name) != columns_.end(); }
  double& operator[](const std::string& name) {
    for (std::size_t i = 0; i < columns_.size(); ++i)
      if (columns_[i] == name) return values_[i];
    throw std::logic_error("no output column " + name);
  }

private:
  const std::vector<std::string> columns_;
  std::vector<double>& values_;
};

// The most shaft angle any DC spends open to both ports.
double cross_connected_deg(const table::Table& table) {
  const auto& area_s = table.column("area_suction").data;
  const auto& area_d = table.column("area_delivery").data;
  const std::size_t n = table.angle.values.size();
  double most = 0;
  for (int k = 0; k < table.chambers; ++k) {
    std::size_t both = 0;
    for (std::size_t j = 0; j < n; ++j) both += area_s[table.index(0, j, k)] > 0 && area_d[table.index(0, j, k)] > 0;
    most = std::max(most, table.angle.period * static_cast<double>(both) / static_cast<double>(n));
  }
  return most;
}

// The sample's table and its geometric outputs. Tip gaps h_t over the revolution: the smallest
// is the contact (or the closest approach without contact rotation), the largest the play that
// the leakage goes through.
solver::GeometryModel sample_geometry(const Study& study, const std::vector<double>& values, const std::string& table_path,
                                      int geometry_threads, std::shared_ptr<const geometry::FilmOrders> film_orders, Outputs& out) {
  const geometry::Pump pump(perturbed_design(study, values));
  geometry::BuildOptions build{study.angle_steps, geometry_threads, {}};
  build.film_orders = std::move(film_orders);
  table::Table table = geometry::build_table(pump, build);
  if (!table_path.empty()) table::write_table(table_path, table);
  const std::vector<double>& h = table.column("gap_height").data;
  if (out.wants("min_tip_gap_um")) out["min_tip_gap_um"] = *std::min_element(h.begin(), h.end()) * 1e3;
  if (out.wants("max_tip_gap_um")) out["max_tip_gap_um"] = *std::max_element(h.begin(), h.end()) * 1e3;
  if (out.wants("cross_connected_deg")) out["cross_connected_deg"] = cross_connected_deg(table);
  solver::GeometryModel geometry(std::move(table));  // (takes over its film columns: read the others first)
  if (out.wants("displacement_cm3_per_rev")) out["displacement_cm3_per_rev"] = geometry.displacement_m3_per_rev() * 1e6;
  return geometry;
}

// One operating point's outputs (NaN where the run has no forces or bearing).
void add_point_outputs(const solver::Result& r, const std::string& label, Outputs& out) {
  const std::pair<const char*, double> results[] = {
      {"delivery_flow_lpm", r.delivery_flow_lpm},
      {"theoretical_flow_lpm", r.theoretical_flow_lpm},
      {"leakage_flow_lpm", r.leakage_flow_lpm},
      {"lateral_leakage_lpm", r.lateral_leakage_lpm},
      {"volumetric_efficiency", r.volumetric_efficiency},
      {"ripple_pp_bar", r.ripple_pp_bar},
      {"flow_ripple_pp_lpm", r.flow_ripple_pp_lpm},
      {"min_chamber_pressure_bar", r.min_chamber_pressure_bar},
      {"max_chamber_pressure_bar", r.max_chamber_pressure_bar},
      {"max_gas_fraction", r.max_gas_fraction},
      {"cavitating_share", r.cavitating_share},
      {"shaft_torque_Nm", r.forces ? r.shaft_torque_Nm : std::nan("")},
      {"hydromechanical_efficiency", r.forces ? r.hydromechanical_efficiency : std::nan("")},
      {"total_efficiency", r.forces ? r.total_efficiency : std::nan("")},
      {"delivery_pressure_bar", r.delivery_pressure_mean_bar},
      {"hydraulic_torque_Nm", r.forces ? r.hydraulic_torque_mean_Nm : std::nan("")},
      {"shaft_bearing_load_max_N", r.forces ? r.shaft_bearing_load_max_N : std::nan("")},
      {"min_film_thickness_um", r.bearing ? r.min_film_thickness_um : std::nan("")},
  };
  for (const auto& [name, value] : results) {
    const std::string key = std::string(name) + "@" + label;
    if (!out.wants(key)) continue;
    if (!std::isfinite(value)) throw NumericalError(fmt::format("{} is not finite", key));
    out[key] = value;
  }
}

}  // namespace

SampleOutcome evaluate_sample(const Study& study, int index, const std::vector<double>& values,
                              const std::string& table_path, int geometry_threads,
                              std::shared_ptr<const geometry::FilmOrders> film_orders) {
  SampleOutcome outcome;
  outcome.index = index;
  outcome.inputs = values;
  Outputs out(study, outcome.outputs);
  const auto geometry_start = std::chrono::steady_clock::now();
  std::optional<solver::GeometryModel> geometry;
  try {
    geometry.emplace(sample_geometry(study, values, table_path, geometry_threads, std::move(film_orders), out));
  } catch (const InputError& e) {
    outcome.status = SampleStatus::invalid_geometry, outcome.reason = e.what();
  } catch (const GeometryError& e) {
    outcome.status = SampleStatus::invalid_geometry, outcome.reason = e.what();
  } catch (const NumericalError& e) {
    outcome.status = SampleStatus::invalid_geometry, outcome.reason = e.what();
  }
  outcome.geometry_s = seconds_since(geometry_start);
  if (outcome.status != SampleStatus::ok) return outcome;
  const auto solve_start = std::chrono::steady_clock::now();
  for (const LabelledPoint& lp : study.points) {
    try {
      add_point_outputs(solver::solve(*geometry, perturbed_model(study, values), lp.point, study.base_operating.options), lp.label,
                        out);
    } catch (const Error& e) {
      outcome.status = SampleStatus::failed;
      outcome.reason = fmt::format("point {}: {}", lp.label, e.what());
      break;
    }
  }
  outcome.solve_s = seconds_since(solve_start);
  return outcome;
}

}  // namespace gerosim::stackup
