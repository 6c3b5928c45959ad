#include "gerosim/geometry/table_build.hpp"

#include <fmt/chrono.h>
#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "gerosim/core/error.hpp"
#include "gerosim/core/parallel.hpp"
#include "gerosim/core/sha256.hpp"
#include "gerosim/core/version.hpp"

namespace gerosim::geometry {

namespace {
using nlohmann::json;

}  // namespace

table::Table build_table(const Pump& pump, const BuildOptions& options) {
  if (options.angle_steps < 16)
    throw InputError(fmt::format("angle_steps = {} is too few: use at least 16", options.angle_steps));
  const int n = options.angle_steps, zo = pump.chambers();
  const double step_deg = pump.period_deg() / n;
  // Two extra angles at each end feed the central differences of dV/dangle with true
  // neighbours rather than wrapped ones (a CAD inner rotor need not be exactly periodic).
  constexpr int halo = 2;
  std::vector<Snapshot> snaps(n + 2 * halo);
  try {
    parallel_for(
        n + 2 * halo, options.threads,
        [&](int i) { snaps[i] = pump.evaluate((i - halo) * step_deg); }, options.progress);
  } catch (const GeometryError&) {
    // Report every interfering angle range at once, not just the first bad angle a worker hit
    // (the scan is only paid for when something is wrong).
    pump.check_no_interference(n);
    throw;
  }

  table::Table t;
  t.chambers = zo;
  t.angle = {"shaft_angle", "deg", {}, pump.period_deg()};
  for (int j = 0; j < n; ++j) t.angle.values.push_back(j * step_deg);
  const auto& d = pump.design();
  json pump_info = {{"inner_teeth", d.inner_teeth},
                    {"outer_teeth", zo},
                    {"width_mm", d.width_mm},
                    {"eccentricity_mm", d.placement.eccentricity_mm},
                    {"angle_steps", n},
                    {"period_deg", pump.period_deg()},
                    {"gap_length_factor", d.gap_length_factor},
                    {"contact_rotation", d.placement.contact_rotation},
                    {"inner_offset_mm", {d.placement.inner_offset_mm.x, d.placement.inner_offset_mm.y}},
                    {"outer_offset_mm", {d.placement.outer_offset_mm.x, d.placement.outer_offset_mm.y}},
                    {"relative_rotation_deg", d.placement.relative_rotation_deg},
                    {"ports", {"suction", "delivery"}},
                    {"outer_tooth_angles_deg", pump.outer_tooth_angles_deg()}};
  t.header_json = json{{"pump", pump_info}}.dump();

  struct Spec {
    const char* name;
    const char* unit;
    std::function<double(const ChamberFeatures&)> get;
  };
  const std::vector<Spec> specs = {
      {"volume", "mm3", [](auto& f) { return f.volume_mm3; }},
      {"area_suction", "mm2", [](auto& f) { return f.port_area_mm2[0]; }},
      {"area_delivery", "mm2", [](auto& f) { return f.port_area_mm2[1]; }},
      {"perimeter_suction", "mm", [](auto& f) { return f.port_perimeter_mm[0]; }},
      {"perimeter_delivery", "mm", [](auto& f) { return f.port_perimeter_mm[1]; }},
      {"dh_suction", "mm", [](auto& f) { return f.port_dh_mm[0]; }},
      {"dh_delivery", "mm", [](auto& f) { return f.port_dh_mm[1]; }},
      {"gap_height", "mm", [](auto& f) { return f.gap_height_mm; }},
      {"gap_length", "mm", [](auto& f) { return f.gap_length_mm; }},
      {"gap_inner_radius", "mm", [](auto& f) { return f.gap_inner_radius_mm; }},
      {"gap_outer_radius", "mm", [](auto& f) { return f.gap_outer_radius_mm; }},
      {"gap_inner_wall_speed", "mm_per_rad", [](auto& f) { return f.gap_inner_wall_speed_mm_per_rad; }},
      {"gap_outer_wall_speed", "mm_per_rad", [](auto& f) { return f.gap_outer_wall_speed_mm_per_rad; }},
  };
  for (const Spec& spec : specs) {
    table::Column& column = t.add_column(spec.name, spec.unit);
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < zo; ++k) column.data[t.index(0, j, k)] = spec.get(snaps[j + halo].chambers[k]);
    if (std::string(spec.name) == "volume") {
      table::Column dv{"dvolume_dangle", "mm3_per_deg", std::vector<double>(t.values_per_column())};
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < zo; ++k) {
          auto v = [&](int dj) { return snaps[j + halo + dj].chambers[k].volume_mm3; };
          dv.data[t.index(0, j, k)] = (-v(2) + 8 * v(1) - 8 * v(-1) + v(-2)) / (12 * step_deg);
        }
      t.columns.push_back(std::move(dv));
    }
  }
  // Speed of the seal itself along the gap (per unit shaft speed): the chambers' volumes move
  // their boundary with the seal, so the flow between chambers is the flow relative to it.
  {
    table::Column& seal = t.add_column("gap_seal_speed", "mm_per_rad");
    const double step_rad = step_deg * 3.14159265358979323846 / 180;
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < zo; ++k) {
        const Vec2 ahead = snaps[j + halo + 1].chambers[k].gap_midpoint, behind = snaps[j + halo - 1].chambers[k].gap_midpoint;
        seal.data[t.index(0, j, k)] = dot(ahead - behind, snaps[j + halo].chambers[k].gap_direction) / (2 * step_rad);
      }
  }
  table::Column& contact = t.add_column("contact_rotation", "deg");
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < zo; ++k) contact.data[t.index(0, j, k)] = snaps[j + halo].contact_rotation_deg;
  return t;
}

void add_provenance(table::Table& table, const Case& c, const std::string& tool) {
  json info = json::parse(table.header_json);
  json files = json::array();
  for (const auto& f : c.cad_files) files.push_back({{"path", f.string()}, {"sha256", sha256_file(f)}});
  info["provenance"] = {
      {"tool", tool},
      {"version", std::string(version())},
      {"git_commit", std::string(git_commit())},
      {"created_utc", fmt::format("{:%Y-%m-%dT%H:%M:%SZ}", fmt::gmtime(std::time(nullptr)))},
      {"case_file", c.path.string()},
      {"case_sha256", sha256_file(c.path)},
      {"case_name", c.name},
      {"cad_files", files},
  };
  info["case"] = json::parse(c.case_json);
  table.header_json = info.dump();
}

}  // namespace gerosim::geometry
