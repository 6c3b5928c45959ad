// Pictures of the geometry: feature curves (SVG), rotor snapshots (SVG), chambers for ParaView.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/geometry/audit.hpp"
#include "gerosim/plot/svg.hpp"
#include "rotor_bodies.hpp"

namespace gerosim::geometry {

namespace {
std::vector<double> column_of(const table::Table& t, const char* name, int dc) {
  std::vector<double> out;
  const auto& data = t.column(name).data;
  for (std::size_t j = 0; j < t.angle.values.size(); ++j) out.push_back(data[t.index(0, j, dc)]);
  return out;
}

std::vector<std::pair<double, double>> pairs(const std::vector<Vec2>& pts) {
  std::vector<std::pair<double, double>> out;
  for (Vec2 p : pts) out.emplace_back(p.x, p.y);
  return out;
}
}  // namespace

void write_feature_plots(const std::filesystem::path& path, const table::Table& t, int dc) {
  const auto& x = t.angle.values;
  using plot::LineChart, plot::Series;
  std::vector<LineChart> charts;
  const std::string tag = fmt::format("DC {}", dc);
  charts.push_back({fmt::format("{}: volume (eq. 1 x width)", tag), "shaft angle [deg]", "volume [mm³]",
                    {{"volume", x, column_of(t, "volume", dc)}}});
  charts.push_back({fmt::format("{}: dV/d(angle)", tag), "shaft angle [deg]", "dV/dangle [mm³/deg]",
                    {{"dV/dangle", x, column_of(t, "dvolume_dangle", dc)}}});
  charts.push_back({fmt::format("{}: port connection area", tag), "shaft angle [deg]", "area [mm²]",
                    {{"suction", x, column_of(t, "area_suction", dc)},
                     {"delivery", x, column_of(t, "area_delivery", dc)}}});
  charts.push_back({fmt::format("{}: hydraulic diameter (eq. 2)", tag), "shaft angle [deg]", "D_H [mm]",
                    {{"suction", x, column_of(t, "dh_suction", dc)},
                     {"delivery", x, column_of(t, "dh_delivery", dc)}}});
  std::vector<double> gap_um = column_of(t, "gap_height", dc);
  for (double& h : gap_um) h *= 1e3;
  charts.push_back({fmt::format("{}: radial gap height h_t to DC {}", tag, (dc + 1) % t.chambers),
                    "shaft angle [deg]", "h_t [µm]", {{"h_t", x, gap_um}}});
  charts.push_back({fmt::format("{}: equivalent gap length l_t", tag), "shaft angle [deg]", "l_t [mm]",
                    {{"l_t", x, column_of(t, "gap_length", dc)}}});
  // The port timing of this DC shaded behind its curves.
  const char* port_names[2] = {"suction", "delivery"};
  const char* port_colours[2] = {"#1f77b4", "#d62728"};
  std::vector<plot::Band> bands;
  for (int port = 0; port < 2; ++port) {
    const std::vector<double> area = column_of(t, port == 0 ? "area_suction" : "area_delivery", dc);
    for (std::size_t j = 0; j < x.size();) {
      if (area[j] <= 0) {
        ++j;
        continue;
      }
      const std::size_t from = j;
      while (j < x.size() && area[j] > 0) ++j;
      bands.push_back({x[from], x[j - 1], port_colours[port], fmt::format("on {}", port_names[port])});
    }
  }
  for (LineChart& chart : charts) chart.bands = bands;
  // Angle axes over exactly one period; quantities that cannot be negative from zero.
  for (std::size_t i : {std::size_t(0), std::size_t(2), std::size_t(3), std::size_t(5)}) charts[i].y_from_zero = true;
  LineChart all{"volume of every DC", "shaft angle [deg]", "volume [mm³]", {}};
  for (int k = 0; k < t.chambers; ++k) all.series.push_back({fmt::format("DC {}", k), x, column_of(t, "volume", k)});
  charts.push_back(all);
  // Kinematic flow: what an ideal pump would deliver.
  std::vector<double> q(x.size(), 0.0);
  for (int k = 0; k < t.chambers; ++k) {
    const auto dv = column_of(t, "dvolume_dangle", k);
    for (std::size_t j = 0; j < x.size(); ++j) q[j] += std::max(0.0, -dv[j]) * 360.0 / 1000.0;
  }
  charts.push_back({"kinematic delivery flow", "shaft angle [deg]", "flow per shaft speed [cm³/rev]",
                    {{"sum of -dV/dangle over compressing DCs", x, q}}});
  for (LineChart& chart : charts) chart.x_from_zero = true;
  charts[6].y_from_zero = true;  // every DC's volume
  write_file_atomically(path, plot::render_svg(charts, 2, 640, 360, fmt::format("{}: chamber features over one outer-rotor revolution", table::case_name(t))));
}

void write_rotor_pictures(const std::filesystem::path& path, const Pump& pump, const std::string& name, int count) {
  std::vector<plot::Drawing> drawings;
  const double pitch = pump.period_deg() / pump.chambers();
  for (int i = 0; i < count; ++i) {
    const double angle = pitch * i / count;
    const Snapshot s = pump.evaluate(angle);
    plot::Drawing d;
    d.title = fmt::format("shaft angle {:.2f} deg (dots: seals, crosses: rotor axes)", angle);
    const PumpDesign& design = pump.design();
    const RotorBodies bodies = rotor_bodies(design, s);
    plot::Shape outer{pairs(bodies.rim), "#d9d9d9", "#000", 1.0, 1.0, true, ""};
    outer.holes.push_back(pairs(bodies.outer));
    d.shapes.push_back(std::move(outer));
    plot::Shape inner{pairs(bodies.inner), "#969696", "#000", 1.0, 1.0, true, ""};
    if (!bodies.bore.empty()) inner.holes.push_back(pairs(bodies.bore));
    d.shapes.push_back(std::move(inner));
    for (int k = 0; k < pump.chambers(); ++k)
      d.shapes.push_back({pairs(s.chamber_polygons[k]), plot::palette(k), "#222", 0.55, 0.6, true,
                          fmt::format("DC{}", k)});
    // The kidneys lie in the plate behind the rotors: drawn over them, translucent, to be seen.
    d.shapes.push_back({pairs(design.suction.points), "#6baed6", "#08519c", 0.3, 1.4, true, "suction"});
    d.shapes.push_back({pairs(design.delivery.points), "#fb6a4a", "#a50f15", 0.3, 1.4, true, "delivery"});
    for (const Groove& g : design.grooves)
      d.shapes.push_back({pairs(g.outline()), g.port == 0 ? "#6baed6" : "#fb6a4a", g.port == 0 ? "#08519c" : "#a50f15", 0.5,
                          1.0, true, ""});
    for (const Seal& seal : s.seals) {
      const Vec2 m = 0.5 * (seal.outer_point + seal.inner_point);
      d.markers.push_back({m.x, m.y, "#d62728", false, ""});
    }
    d.markers.push_back({s.inner_pose.origin.x, s.inner_pose.origin.y, "#000", true, ""});
    d.markers.push_back({s.outer_pose.origin.x, s.outer_pose.origin.y, "#000", true, ""});
    drawings.push_back(std::move(d));
  }
  write_file_atomically(path, plot::render_svg(drawings, 2, 480, fmt::format("{}: rotors, chambers and ports over one tooth pitch", name)));
}

}  // namespace gerosim::geometry
