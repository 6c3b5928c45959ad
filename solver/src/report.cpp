#include "gerosim/solver/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/plot/svg.hpp"

namespace gerosim::solver {

namespace {
using nlohmann::json;
constexpr double to_lpm = 60000.0;
double gauge_bar(double pa) { return (pa - 1e5) / 1e5; }

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json summary(const Result& r, const GeometryModel& g, const Result* fixed = nullptr) {
  if (!r.failure.empty())
    return {{"speed_rpm", r.point.speed_rpm},
            {"delivery_condition", r.point.load_orifice_area_m2 ? "load_orifice" : "fixed_pressure"},
            {"load_orifice_mm2", r.point.load_orifice_area_m2 ? json(*r.point.load_orifice_area_m2 * 1e6) : json(nullptr)},
            {"delivery_pressure_bar", r.point.delivery_pressure_Pa ? json(gauge_bar(*r.point.delivery_pressure_Pa)) : json(nullptr)},
            {"status", "failed"},
            {"error", r.failure}};
  json spectrum = json::array();
  for (std::size_t i = 0; i < std::min<std::size_t>(r.spectrum.size(), 3 * g.chambers()); ++i)
    spectrum.push_back({{"frequency_hz", r.spectrum[i].first}, {"amplitude", r.spectrum[i].second}});
  return {{"speed_rpm", r.point.speed_rpm},
          {"status", "ok"},
          {"shaft_frequency_hz", r.point.speed_rpm / 60},
          {"delivery_condition", r.point.load_orifice_area_m2 ? "load_orifice" : "fixed_pressure"},
          {"load_orifice_mm2", r.point.load_orifice_area_m2 ? json(*r.point.load_orifice_area_m2 * 1e6) : json(nullptr)},
          {"suction_pressure_bar", gauge_bar(r.point.suction_pressure_Pa)},
          {"delivery_pressure_bar", r.delivery_pressure_mean_bar},
          {"delivery_flow_lpm", r.delivery_flow_lpm},
          {"suction_flow_lpm", r.suction_flow_lpm},
          {"theoretical_flow_lpm", r.theoretical_flow_lpm},
          {"leakage_flow_lpm", r.leakage_flow_lpm},
          {"lateral_leakage_lpm", r.lateral_leakage_lpm},
          {"volumetric_efficiency", r.volumetric_efficiency},
          {"ripple_pp_bar", r.ripple_pp_bar},
          {"flow_ripple_pp_lpm", r.flow_ripple_pp_lpm},
          {"ripple_frequency_hz", r.ripple_frequency_hz},
          {"spectrum_of", !r.point.load_orifice_area_m2 ? "delivery_flow_lpm" : r.line ? "sensor_pressure_bar" : "delivery_pressure_bar"},
          {"spectrum", spectrum},
          {"min_chamber_pressure_bar", r.min_chamber_pressure_bar},
          {"max_gas_fraction", r.max_gas_fraction},
          {"cavitating_share", r.cavitating_share},
          {"drain_flow_lpm", r.drain_flow_lpm},
          {"shaft_torque_Nm", r.forces ? number(r.shaft_torque_Nm) : json(nullptr)},
          {"friction_torque_Nm", r.friction_torque_Nm},
          {"friction_torque_parts_Nm", {{"face_drag_inner", r.friction.face_drag_inner_Nm},
                                        {"face_drag_outer", r.friction.face_drag_outer_Nm},
                                        {"journal_bearing", r.friction.bearing_Nm},
                                        {"tip_gaps", r.friction.tip_drag_Nm},
                                        {"seals", r.friction.seals_Nm}}},
          {"shaft_power_W", r.forces ? number(r.shaft_power_W) : json(nullptr)},
          {"hydraulic_power_W", r.hydraulic_power_W},
          {"hydromechanical_efficiency", r.forces ? number(r.hydromechanical_efficiency) : json(nullptr)},
          {"total_efficiency", r.forces ? number(r.total_efficiency) : json(nullptr)},
          {"axial_force_mean_N", r.axial_force_mean_N},
          {"axial_force_max_N", r.axial_force_max_N},
          {"mass_balance_error", r.mass_balance_error},
          {"revolutions", r.revolutions},
          {"cycles", r.cycles},
          {"steps_per_revolution", r.steps_per_revolution},
          {"rhs_per_revolution", r.rhs_per_revolution},
          {"error_test_failures_per_revolution", r.error_test_failures_per_revolution},
          {"jacobians_per_revolution", r.jacobians_per_revolution},
          {"wall_time_s", r.wall_time_s},
          {"mean_tip_gap_um", r.mean_tip_gap_um},
          {"hydraulic_torque_Nm", r.forces ? number(r.hydraulic_torque_mean_Nm) : json(nullptr)},
          {"hydraulic_torque_pp_Nm", r.forces ? number(r.hydraulic_torque_pp_Nm) : json(nullptr)},
          {"shaft_bearing_load_mean_N", r.forces ? number(r.shaft_bearing_load_mean_N) : json(nullptr)},
          {"shaft_bearing_load_max_N", r.forces ? number(r.shaft_bearing_load_max_N) : json(nullptr)},
          {"outer_rotor_load_mean_N", r.forces ? number(r.outer_rotor_load_mean_N) : json(nullptr)},
          {"outer_rotor_load_max_N", r.forces ? number(r.outer_rotor_load_max_N) : json(nullptr)},
          {"loads_note", r.forces ? "" : "the table has no force columns (format 1.0): rebuild it with gerosim-geom build"},
          {"bearing", r.bearing ? json{{"min_film_thickness_um", r.min_film_thickness_um},
                                       {"max_eccentricity_ratio", r.max_eccentricity_ratio},
                                       {"friction_torque_mean_Nm", r.bearing_friction_torque_mean_Nm},
                                       {"bearing_load_max_N", r.outer_rotor_load_max_N},
                                       {"orbit_max_displacement_um", r.orbit_max_displacement_um},
                                       {"micro_motion", fixed != nullptr}}
                                : json(nullptr)},
          {"line", r.line ? json{{"sensor_pressure_mean_bar", r.sensor_pressure_mean_bar},
                                 {"sensor_ripple_pp_bar", r.sensor_ripple_pp_bar}}
                          : json(nullptr)},
          {"fixed_nominal_position", fixed ? json{{"delivery_flow_lpm", fixed->delivery_flow_lpm},
                                                  {"volumetric_efficiency", fixed->volumetric_efficiency},
                                                  {"leakage_flow_lpm", fixed->leakage_flow_lpm},
                                                  {"mean_tip_gap_um", fixed->mean_tip_gap_um},
                                                  {"ripple_pp_bar", fixed->ripple_pp_bar},
                                                  {"volumetric_efficiency_change", r.volumetric_efficiency - fixed->volumetric_efficiency}}
                                           : json(nullptr)}};
}
}  // namespace

std::string result_json(const Result& r, const GeometryModel& g, int indent, const Result* fixed_nominal) {
  return summary(r, g, fixed_nominal).dump(indent);
}

void write_time_series_csv(const std::filesystem::path& path, const Result& r) {
  write_file_atomically(path, [&](std::ostream& out) {
    const std::size_t zo = r.last_cycle.empty() ? 0 : r.last_cycle[0].chamber_pressure_Pa.size();
    out << "time_s,shaft_angle_deg";
    for (std::size_t k = 0; k < zo; ++k) out << ",p_dc" << k << "_bar";
    for (std::size_t k = 0; k < zo; ++k) out << ",V_dc" << k << "_mm3";
    out << ",p_suction_port_bar,p_delivery_port_bar,delivery_flow_lpm,suction_flow_lpm,inner_force_x_N,inner_force_y_N,"
           "outer_force_x_N,outer_force_y_N,hydraulic_torque_Nm,outer_centre_x_um,outer_centre_y_um,min_film_um,"
           "mean_tip_gap_um,p_sensor_bar\n";
    for (const Sample& s : r.last_cycle) {
      out << fmt::format("{:.9g},{:.6f}", s.time_s, s.shaft_angle_deg);
      for (double p : s.chamber_pressure_Pa) out << fmt::format(",{:.6g}", gauge_bar(p));
      for (double v : s.chamber_volume_m3) out << fmt::format(",{:.6g}", v * 1e9);
      out << fmt::format(",{:.6g},{:.6g},{:.6g},{:.6g}", gauge_bar(s.suction_port_pressure_Pa),
                         gauge_bar(s.delivery_port_pressure_Pa), s.delivery_flow_m3_s * to_lpm, s.suction_flow_m3_s * to_lpm);
      auto cell = [](double v) { return std::isfinite(v) ? fmt::format(",{:.6g}", v) : std::string(","); };
      out << cell(s.inner_force_N[0]) << cell(s.inner_force_N[1]) << cell(s.outer_force_N[0]) << cell(s.outer_force_N[1])
          << cell(s.hydraulic_torque_Nm) << cell(s.outer_centre_m[0] * 1e6) << cell(s.outer_centre_m[1] * 1e6)
          << cell(s.bearing.min_film_m > 0 ? s.bearing.min_film_m * 1e6 : std::nan("")) << cell(s.mean_gap_height_m * 1e6)
          << cell(gauge_bar(s.sensor_pressure_Pa)) << "\n";
    }
  });
}

void write_result_plots(const std::filesystem::path& folder, const Result& r, const FluidProperties& fluid) {
  using plot::LineChart, plot::Series;
  std::vector<double> angle, pd, qd, hz, amp;
  for (const Sample& s : r.last_cycle) {
    angle.push_back(s.shaft_angle_deg);
    pd.push_back(gauge_bar(s.delivery_port_pressure_Pa));
    qd.push_back(s.delivery_flow_m3_s * to_lpm);
  }
  for (auto [f, a] : r.spectrum) hz.push_back(f), amp.push_back(a);
  const std::string tag = fmt::format("{:.0f} rpm, {:.2f} bar", r.point.speed_rpm, r.delivery_pressure_mean_bar);
  std::vector<LineChart> charts;
  charts.push_back({"delivery port pressure (" + tag + ")", "shaft angle [deg]", "pressure [bar gauge]", {{"p_delivery", angle, pd}}});
  charts.push_back({"delivery flow (" + tag + ")", "shaft angle [deg]", "flow [L/min]",
                    {{"delivered", angle, qd}, {"theoretical mean", {angle.front(), angle.back()},
                                               {r.theoretical_flow_lpm, r.theoretical_flow_lpm}, "#777", true}}});
  charts.push_back({fmt::format("spectrum of the {} (fundamental {:.1f} Hz)",
                                r.point.load_orifice_area_m2 ? "delivery pressure" : "delivery flow", r.ripple_frequency_hz),
                    "frequency [Hz]", r.point.load_orifice_area_m2 ? "amplitude [bar]" : "amplitude [L/min]", {{"amplitude", hz, amp}}});
  write_file_atomically(folder / "ripple.svg", plot::render_svg(charts, 1, 900, 340));

  LineChart pv{"chamber pressure vs volume over one outer-rotor revolution (" + tag + ")", "chamber volume [mm3]",
               "pressure [bar gauge]", {}};
  const std::size_t zo = r.last_cycle.empty() ? 0 : r.last_cycle[0].chamber_pressure_Pa.size();
  for (std::size_t k = 0; k < zo; ++k) {
    Series s{fmt::format("DC {}", k), {}, {}};
    for (const Sample& x : r.last_cycle) s.x.push_back(x.chamber_volume_m3[k] * 1e9), s.y.push_back(gauge_bar(x.chamber_pressure_Pa[k]));
    pv.series.push_back(std::move(s));
  }
  const double psat = gauge_bar(fluid.saturation_pressure_Pa);
  double v_max = 0;
  for (const Sample& x : r.last_cycle)
    for (double v : x.chamber_volume_m3) v_max = std::max(v_max, v * 1e9);
  pv.series.push_back({"saturation pressure", {0, v_max}, {psat, psat}, "#999", true});
  LineChart p_angle{"chamber pressures vs shaft angle (" + tag + ")", "shaft angle [deg]", "pressure [bar gauge]", {}};
  for (std::size_t k = 0; k < zo; ++k) {
    Series s{fmt::format("DC {}", k), angle, {}};
    for (const Sample& x : r.last_cycle) s.y.push_back(gauge_bar(x.chamber_pressure_Pa[k]));
    p_angle.series.push_back(std::move(s));
  }
  write_file_atomically(folder / "pv_loop.svg", plot::render_svg(std::vector<LineChart>{pv, p_angle}, 1, 900, 420));

  if (r.forces) {
    Series inner{"on the inner rotor (shaft bearings)", angle, {}}, outer{"on the outer rotor (journal bearing)", angle, {}};
    Series torque{"hydraulic torque (without friction)", angle, {}};
    for (const Sample& x : r.last_cycle) {
      inner.y.push_back(std::hypot(x.inner_force_N[0], x.inner_force_N[1]));
      outer.y.push_back(std::hypot(x.outer_force_N[0], x.outer_force_N[1]));
      torque.y.push_back(x.hydraulic_torque_Nm);
    }
    const std::vector<LineChart> loads = {
        {"pressure force on the rotors (" + tag + ")", "shaft angle [deg]", "force [N]", {inner, outer}},
        {fmt::format("hydraulic torque on the shaft, mean {:.3f} N m ({})", r.hydraulic_torque_mean_Nm, tag), "shaft angle [deg]",
         "torque [N m]", {torque}}};
    write_file_atomically(folder / "loads.svg", plot::render_svg(loads, 1, 900, 340));
  }
  if (r.bearing) {
    Series orbit{"outer-rotor centre", {}, {}}, film{"minimum film", angle, {}};
    for (const Sample& x : r.last_cycle) {
      orbit.x.push_back(x.outer_centre_m[0] * 1e6), orbit.y.push_back(x.outer_centre_m[1] * 1e6);
      film.y.push_back(x.bearing.min_film_m * 1e6);
    }
    const double c = r.max_eccentricity_ratio > 0 ? r.orbit_max_displacement_um / r.max_eccentricity_ratio : 0;
    Series circle{"clearance circle", {}, {}, "#999", true};
    for (int i = 0; i <= 72; ++i) circle.x.push_back(c * std::cos(i * 0.0872664626)), circle.y.push_back(c * std::sin(i * 0.0872664626));
    const std::vector<LineChart> charts = {
        {fmt::format("outer-rotor centre in the bore over one revolution ({})", tag), "x [um]", "y [um]", {orbit, circle}},
        {fmt::format("journal-bearing minimum film thickness, min {:.2f} um", r.min_film_thickness_um), "shaft angle [deg]",
         "film thickness [um]", {film}}};
    write_file_atomically(folder / "orbit.svg", plot::render_svg(charts, 2, 560, 520));
  }
  if (r.line) {
    Series sensor{"sensor", angle, {}};
    for (const Sample& x : r.last_cycle) sensor.y.push_back(gauge_bar(x.sensor_pressure_Pa));
    write_file_atomically(folder / "ripple_sensor.svg",
                          plot::render_svg(std::vector<LineChart>{{fmt::format("pressure at the line's sensor, {:.2f} bar peak-to-peak ({})",
                                                                               r.sensor_ripple_pp_bar, tag),
                                                                   "shaft angle [deg]", "pressure [bar gauge]", {sensor}}},
                                           1, 900, 380));
  }
}

void write_sensor_ripple(const std::filesystem::path& folder, const std::vector<Result>& results) {
  plot::LineChart chart{"delivery pressure ripple at the sensor (paper figure 10)", "shaft angle [deg]",
                        "pressure - mean [bar]", {}};
  json all = json::array();
  std::string csv = "speed_rpm,shaft_angle_deg,p_sensor_bar\n";
  for (const Result& r : results) {
    if (!r.failure.empty() || !r.line) {
      all.push_back({{"speed_rpm", r.point.speed_rpm}, {"status", "failed"}, {"error", r.failure.empty() ? "no line" : r.failure}});
      continue;
    }
    plot::Series s{fmt::format("{:.0f} rpm", r.point.speed_rpm), {}, {}};
    for (const Sample& x : r.last_cycle) {
      s.x.push_back(x.shaft_angle_deg - r.last_cycle.front().shaft_angle_deg);
      s.y.push_back(gauge_bar(x.sensor_pressure_Pa) - r.sensor_pressure_mean_bar);
      csv += fmt::format("{},{:.6f},{:.6g}\n", r.point.speed_rpm, s.x.back(), gauge_bar(x.sensor_pressure_Pa));
    }
    chart.series.push_back(std::move(s));
    all.push_back({{"speed_rpm", r.point.speed_rpm},
                   {"status", "ok"},
                   {"sensor_pressure_mean_bar", r.sensor_pressure_mean_bar},
                   {"sensor_ripple_pp_bar", r.sensor_ripple_pp_bar},
                   {"ripple_frequency_hz", r.ripple_frequency_hz},
                   {"delivery_flow_lpm", r.delivery_flow_lpm}});
  }
  write_file_atomically(folder / "ripple_sensor.svg", plot::render_svg(std::vector<plot::LineChart>{chart}, 1, 900, 420));
  write_file_atomically(folder / "ripple_sensor.csv", csv);
  write_file_atomically(folder / "ripple_sensor.json", all.dump(2) + "\n");
}

void write_sweep_outputs(const std::filesystem::path& folder, const std::vector<Result>& results, const GeometryModel& g) {
  json all = json::array();
  for (const Result& r : results) all.push_back(summary(r, g));
  write_file_atomically(folder / "sweep.json", all.dump(2));
  write_file_atomically(folder / "sweep.csv", [&](std::ostream& out) {
    out << "status,speed_rpm,load_orifice_mm2,delivery_pressure_bar,delivery_flow_lpm,theoretical_flow_lpm,leakage_flow_lpm,"
           "volumetric_efficiency,ripple_pp_bar,flow_ripple_pp_lpm,ripple_frequency_hz,min_chamber_pressure_bar,revolutions\n";
    for (const Result& r : results)
      if (!r.failure.empty())
        out << fmt::format("failed,{},{},{},,,,,,,,,\n", r.point.speed_rpm,
                           r.point.load_orifice_area_m2 ? fmt::format("{:.6g}", *r.point.load_orifice_area_m2 * 1e6) : "",
                           r.point.delivery_pressure_Pa ? fmt::format("{:.6g}", gauge_bar(*r.point.delivery_pressure_Pa)) : "");
      else
      out << fmt::format("ok,{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.4g}\n", r.point.speed_rpm,
                         r.point.load_orifice_area_m2 ? fmt::format("{:.6g}", *r.point.load_orifice_area_m2 * 1e6) : "",
                         r.delivery_pressure_mean_bar, r.delivery_flow_lpm, r.theoretical_flow_lpm, r.leakage_flow_lpm,
                         r.volumetric_efficiency, r.ripple_pp_bar, r.flow_ripple_pp_lpm, r.ripple_frequency_hz,
                         r.min_chamber_pressure_bar, r.revolutions);
  });
  std::map<double, std::vector<const Result*>> by_speed;
  for (const Result& r : results)
    if (r.failure.empty()) by_speed[r.point.speed_rpm].push_back(&r);
  plot::LineChart pq{"steady-state pressure-flow curves (paper figure 9)", "delivery pressure [bar gauge]", "delivery flow [L/min]", {}};
  plot::LineChart eta{"volumetric efficiency", "delivery pressure [bar gauge]", "volumetric efficiency [-]", {}};
  for (auto& [speed, points] : by_speed) {
    std::sort(points.begin(), points.end(), [](auto* a, auto* b) { return a->delivery_pressure_mean_bar < b->delivery_pressure_mean_bar; });
    plot::Series q{fmt::format("{:.0f} rpm", speed), {}, {}}, e{fmt::format("{:.0f} rpm", speed), {}, {}};
    for (const Result* r : points) {
      q.x.push_back(r->delivery_pressure_mean_bar), q.y.push_back(r->delivery_flow_lpm);
      e.x.push_back(r->delivery_pressure_mean_bar), e.y.push_back(r->volumetric_efficiency);
    }
    pq.series.push_back(q);
    eta.series.push_back(e);
  }
  write_file_atomically(folder / "pq_curves.svg", plot::render_svg(std::vector<plot::LineChart>{pq, eta}, 2, 640, 440));
}

}  // namespace gerosim::solver
