#include "gerosim/solver/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/plot/svg.hpp"

namespace gerosim::solver {

namespace {
using nlohmann::json;
constexpr double to_lpm = 60000.0;
double gauge_bar(double pa) { return (pa - 1e5) / 1e5; }

json summary(const Result& r, const GeometryModel& g) {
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
          {"spectrum_of", r.point.load_orifice_area_m2 ? "delivery_pressure_bar" : "delivery_flow_lpm"},
          {"spectrum", spectrum},
          {"min_chamber_pressure_bar", r.min_chamber_pressure_bar},
          {"cavitation_fraction", r.cavitation_fraction},
          {"mass_balance_error", r.mass_balance_error},
          {"revolutions", r.revolutions},
          {"cycles", r.cycles},
          {"steps_per_revolution", r.steps_per_revolution},
          {"rhs_per_revolution", r.rhs_per_revolution},
          {"error_test_failures_per_revolution", r.error_test_failures_per_revolution},
          {"jacobians_per_revolution", r.jacobians_per_revolution},
          {"wall_time_s", r.wall_time_s},
          {"hydraulic_torque_Nm", nullptr},
          {"hydraulic_torque_note", "needs per-chamber torque columns in the table (not built yet)"}};
}
}  // namespace

std::string result_json(const Result& r, const GeometryModel& g, int indent) { return summary(r, g).dump(indent); }

void write_time_series_csv(const std::filesystem::path& path, const Result& r) {
  write_file_atomically(path, [&](std::ostream& out) {
    const std::size_t zo = r.last_cycle.empty() ? 0 : r.last_cycle[0].chamber_pressure_Pa.size();
    out << "time_s,shaft_angle_deg";
    for (std::size_t k = 0; k < zo; ++k) out << ",p_dc" << k << "_bar";
    for (std::size_t k = 0; k < zo; ++k) out << ",V_dc" << k << "_mm3";
    out << ",p_suction_port_bar,p_delivery_port_bar,delivery_flow_lpm,suction_flow_lpm\n";
    for (const Sample& s : r.last_cycle) {
      out << fmt::format("{:.9g},{:.6f}", s.time_s, s.shaft_angle_deg);
      for (double p : s.chamber_pressure_Pa) out << fmt::format(",{:.6g}", gauge_bar(p));
      for (double v : s.chamber_volume_m3) out << fmt::format(",{:.6g}", v * 1e9);
      out << fmt::format(",{:.6g},{:.6g},{:.6g},{:.6g}\n", gauge_bar(s.suction_port_pressure_Pa),
                         gauge_bar(s.delivery_port_pressure_Pa), s.delivery_flow_m3_s * to_lpm, s.suction_flow_m3_s * to_lpm);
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
