// Port timing analysis of a table: connection stretches per DC, the trapped chambers' pressure
// estimate and the timing chart (audit.hpp, docs/port-plate.md).
#include <fmt/format.h>

#include <algorithm>

#include <cmath>
#include <nlohmann/json.hpp>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/geometry/audit.hpp"
#include "gerosim/plot/svg.hpp"

namespace gerosim::geometry {

namespace {

const char* state_at(double area_suction, double area_delivery) {
  if (area_suction > 0 && area_delivery > 0) return "both";
  if (area_suction > 0) return "suction";
  if (area_delivery > 0) return "delivery";
  return "trapped";
}

double port_pressure(const std::string& state, const TimingConditions& c) {
  if (state == "suction") return c.suction_pressure_bar;
  if (state == "delivery") return c.delivery_pressure_bar;
  return 0.5 * (c.suction_pressure_bar + c.delivery_pressure_bar);  // cross-connected: in between
}

// A leak-free trapped chamber, from the stretch's start: p = p0 + K ln(V0 / V).
double trapped_pressure(const ConnectionInterval& s, double volume_mm3, const TimingConditions& c) {
  return s.start_pressure_bar + c.bulk_modulus_bar * std::log(s.volume_from_mm3 / volume_mm3);
}

const char* state_colour(const std::string& state) {
  if (state == "suction") return "#1f77b4";
  if (state == "delivery") return "#d62728";
  if (state == "both") return "#9467bd";
  return "#7f7f7f";
}

}  // namespace

std::vector<ConnectionInterval> connection_intervals(const table::Table& t, const TimingConditions& c) {
  const auto& volume = t.column("volume").data;
  const auto& area_s = t.column("area_suction").data;
  const auto& area_d = t.column("area_delivery").data;
  const std::size_t n = t.angle.values.size();
  std::vector<ConnectionInterval> out;
  for (int k = 0; k < t.chambers; ++k) {
    auto state = [&](std::size_t j) {
      const std::size_t i = t.index(0, j % n, k);
      return std::string(state_at(area_s[i], area_d[i]));
    };
    auto angle = [&](std::size_t j) { return t.angle.values[j % n] + (j >= n ? t.angle.period : 0.0); };
    // Start at a change of state so that no stretch is cut by the period's end.
    std::size_t first = 0;
    for (std::size_t j = 0; j < n; ++j)
      if (state(j) != state((j + n - 1) % n)) {
        first = j;
        break;
      }
    std::vector<ConnectionInterval> dc;
    std::vector<std::pair<std::size_t, std::size_t>> spans;  // table angle indices (may pass n) of each stretch
    for (std::size_t j = first; j < first + n;) {
      ConnectionInterval s{k, state(j), angle(j), 0, volume[t.index(0, j % n, k)], 0};
      std::size_t end = j;
      while (end + 1 < first + n && state(end + 1) == s.state) ++end;
      s.to_deg = angle(end);
      s.volume_to_mm3 = volume[t.index(0, end % n, k)];
      dc.push_back(s);
      spans.push_back({j, end});
      j = end + 1;
    }
    for (std::size_t m = 0; m < dc.size(); ++m) {
      ConnectionInterval& s = dc[m];
      const auto [from, to] = spans[m];
      if (s.state != "trapped") {
        s.start_pressure_bar = s.end_pressure_bar = s.peak_pressure_bar = s.lowest_pressure_bar = port_pressure(s.state, c);
        continue;
      }
      const std::string before = dc.size() > 1 ? dc[(m + dc.size() - 1) % dc.size()].state : "suction";
      s.start_pressure_bar = port_pressure(before, c);
      double v_min = s.volume_from_mm3, v_max = s.volume_from_mm3;
      for (std::size_t j = from; j <= to; ++j) {
        const double v = volume[t.index(0, j % n, k)];
        v_min = std::min(v_min, v), v_max = std::max(v_max, v);
      }
      s.end_pressure_bar = trapped_pressure(s, s.volume_to_mm3, c);
      s.peak_pressure_bar = trapped_pressure(s, v_min, c);
      s.lowest_pressure_bar = trapped_pressure(s, v_max, c);
    }
    out.insert(out.end(), dc.begin(), dc.end());
  }
  return out;
}

std::string connection_intervals_json(const std::vector<ConnectionInterval>& intervals, const TimingConditions& c) {
  nlohmann::json j;
  j["conditions"] = {{"suction_pressure_bar", c.suction_pressure_bar},
                     {"delivery_pressure_bar", c.delivery_pressure_bar},
                     {"bulk_modulus_bar", c.bulk_modulus_bar},
                     {"note", "gauge pressures; a trapped chamber without leakage, p = p0 + K ln(V0/V)"}};
  j["intervals"] = nlohmann::json::array();
  for (const auto& s : intervals) {
    nlohmann::json e{{"dc", s.dc},
                     {"state", s.state},
                     {"from_deg", s.from_deg},
                     {"to_deg", s.to_deg},
                     {"volume_from_mm3", s.volume_from_mm3},
                     {"volume_to_mm3", s.volume_to_mm3}};
    if (s.state == "trapped") {
      e["start_pressure_bar"] = s.start_pressure_bar;
      e["end_pressure_bar"] = s.end_pressure_bar;
      e["peak_pressure_bar"] = s.peak_pressure_bar;
      e["lowest_pressure_bar"] = s.lowest_pressure_bar;
    }
    j["intervals"].push_back(e);
  }
  return j.dump(2);
}

std::string connection_intervals_text(const std::vector<ConnectionInterval>& intervals, int dc) {
  std::string s;
  for (const auto& i : intervals) {
    if (i.dc != dc) continue;
    s += fmt::format("DC {} {:<8} {:8.2f} .. {:8.2f} deg  V {:8.3f} -> {:8.3f} mm³", i.dc, i.state, i.from_deg, i.to_deg,
                     i.volume_from_mm3, i.volume_to_mm3);
    if (i.state == "trapped")
      s += fmt::format("  p {:.2f} -> {:.2f} bar (peak {:.2f}, lowest {:.2f}{})", i.start_pressure_bar, i.end_pressure_bar,
                       i.peak_pressure_bar, i.lowest_pressure_bar,
                       i.lowest_pressure_bar < -1 ? ": below 0 bar absolute, cavitation" : "");
    s += "\n";
  }
  return s;
}

void write_timing_chart(const std::filesystem::path& path, const table::Table& t, const TimingConditions& c, int dc,
                        const std::string& name) {
  const std::vector<ConnectionInterval> all = connection_intervals(t, c);
  const std::size_t n = t.angle.values.size();
  const double period = t.angle.period, a0 = t.angle.values[0], step = period / static_cast<double>(n);
  // Angles from a0 over one period; stretches that wrap are drawn in two parts.
  std::vector<plot::Band> bands;
  std::vector<double> x, volume, pressure;
  const auto& v = t.column("volume").data;
  for (std::size_t j = 0; j < n; ++j) {
    x.push_back(t.angle.values[j]);
    volume.push_back(v[t.index(0, j, dc)]);
    pressure.push_back(NAN);
  }
  for (const auto& s : all) {
    if (s.dc != dc) continue;
    const double from = s.from_deg - 0.5 * step, to = s.to_deg + 0.5 * step;
    const std::string label = s.state == "both" ? "both ports" : s.state;
    // A trapped stretch is a degree or two: darker, or it would not be seen.
    const double opacity = s.state == "trapped" || s.state == "both" ? 0.45 : 0.12;
    auto band = [&](double x0, double x1) {
      bands.push_back({std::max(x0, a0), std::min(x1, a0 + period), state_colour(s.state), label, opacity});
    };
    if (from < a0) band(from + period, a0 + period), band(a0, to);
    else if (to > a0 + period) band(from, a0 + period), band(a0, to - period);
    else band(from, to);
    for (std::size_t j = 0; j < n; ++j) {
      double a = t.angle.values[j];
      if (a < s.from_deg - 1e-9) a += period;
      if (a < s.from_deg - 1e-9 || a > s.to_deg + 1e-9) continue;
      pressure[j] = s.state == "trapped" ? trapped_pressure(s, volume[j], c) : port_pressure(s.state, c);
    }
  }
  plot::LineChart vol{fmt::format("DC {}: volume and port connection (timing chart)", dc), "shaft angle [deg]",
                      "volume [mm³]", {{"volume", x, volume, "#222"}}};
  vol.bands = bands;
  vol.x_from_zero = vol.y_from_zero = true;
  // The dead centres: smallest volume (TDC, where delivery ends) and largest (BDC).
  const auto [smallest, largest] = std::minmax_element(volume.begin(), volume.end());
  const std::vector<plot::Event> centres{{x[static_cast<std::size_t>(smallest - volume.begin())],
                                          fmt::format("TDC {:.1f}°", x[static_cast<std::size_t>(smallest - volume.begin())])},
                                         {x[static_cast<std::size_t>(largest - volume.begin())],
                                          fmt::format("BDC {:.1f}°", x[static_cast<std::size_t>(largest - volume.begin())])}};
  vol.events = centres;
  plot::LineChart p{fmt::format("DC {}: pressure without leakage ({} bar delivery, K = {} bar)", dc,
                                c.delivery_pressure_bar, c.bulk_modulus_bar),
                    "shaft angle [deg]", "pressure [bar gauge]", {{"chamber pressure", x, pressure, "#222"}}};
  p.bands = bands;
  p.x_from_zero = true;
  p.events = centres;
  write_file_atomically(path, plot::render_svg({vol, p}, 1, 900, 330, fmt::format("{}: port timing of DC {}", name.empty() ? table::case_name(t) : name, dc)));
}

}  // namespace gerosim::geometry
