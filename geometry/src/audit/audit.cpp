#include "gerosim/geometry/audit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "gerosim/core/error.hpp"

namespace gerosim::geometry {

using nlohmann::json;

namespace {

// Design rules on the table (docs/cli-gerosim-geom.md): errors make a pump that cannot work,
// warnings one that works badly.
void add_design_rule_findings(Audit& a, const table::Table& t) {
  const auto& volume = t.column("volume").data;
  const auto& dvolume = t.column("dvolume_dangle").data;
  const auto& area_s = t.column("area_suction").data;
  const auto& area_d = t.column("area_delivery").data;
  const std::size_t n = t.angle.values.size();
  const int zo = t.chambers;
  auto add = [&](const char* severity, const char* rule, std::string message) {
    a.findings.push_back({severity, rule, std::move(message)});
  };
  const char* names[2] = {"suction", "delivery"};
  for (int port = 0; port < 2; ++port)
    if (!(a.port_area_max_mm2[port] > 0))
      add("error", "port_never_opens",
          fmt::format("the {} port never opens to any chamber: it lies outside the rotors' swept region or is too small; "
                      "check its outline and the housing origin ('axis' of the port file)",
                      names[port]));
  // A chamber open to both ports for most of the time it is open at all: one port drawn twice or
  // overlapping kidneys, not a timing choice.
  std::vector<bool> cross_connected(static_cast<std::size_t>(zo), false);
  for (int k = 0; k < zo; ++k) {
    std::size_t both = 0, any = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t i = t.index(0, j, k);
      both += area_s[i] > 0 && area_d[i] > 0;
      any += area_s[i] > 0 || area_d[i] > 0;
    }
    if (any > 0 && both > any / 2) {
      cross_connected[static_cast<std::size_t>(k)] = true;
      add("error", "ports_cross_connect",
          fmt::format("DC {} is open to both ports at {:.0f} % of the angles at which it is open at all: the suction and "
                      "delivery kidneys overlap (or are one kidney twice)",
                      k, 100.0 * static_cast<double>(both) / static_cast<double>(any)));
    }
  }
  // Which way the pump pumps: the suction port should be open while chambers grow.
  double suction_work = 0, delivery_work = 0;
  for (std::size_t i = 0; i < volume.size() && i < n * static_cast<std::size_t>(zo); ++i)
    suction_work += area_s[i] * dvolume[i], delivery_work += area_d[i] * dvolume[i];
  if (suction_work < 0 && delivery_work > 0)
    add("warning", "ports_swapped",
        "the suction port is open while chambers shrink and the delivery port while they grow: suction and delivery are "
        "swapped against the rotation sense (counter-clockwise drive, docs/conventions.md); swap the port files");
  for (const TimingFault& f : a.faults)
    if (!cross_connected[static_cast<std::size_t>(f.dc)])
      add("warning", f.kind == "trapped" ? "trapped_chamber" : "cross_porting",
          f.kind == "trapped"
              ? fmt::format("DC {} is trapped (no port) from {:.2f} to {:.2f} deg while its volume changes by {:.4g} mm³: "
                            "pressure peaks or cavitation; shorten the land or add a relief groove",
                            f.dc, f.from_deg, f.to_deg, f.worst)
              : fmt::format("DC {} connects both ports from {:.2f} to {:.2f} deg (up to {:.4g} mm²): a short circuit "
                            "from delivery to suction; widen the land between the kidneys",
                            f.dc, f.from_deg, f.to_deg, f.worst));
  if (a.volume_continuity_residual > 1e-2)
    add("warning", "volume_jump",
        fmt::format("the chamber volumes jump between angles ({:.3g} of the swing beyond what dV/dangle explains): a seal "
                    "moves abruptly; refine the profiles or check for rotors that touch",
                    a.volume_continuity_residual));
  double swing_lo = 1e300, swing_hi = 0;
  for (const ChamberAudit& c : a.chambers)
    swing_lo = std::min(swing_lo, c.volume_max_mm3 - c.volume_min_mm3), swing_hi = std::max(swing_hi, c.volume_max_mm3 - c.volume_min_mm3);
  if (swing_hi > 0 && (swing_hi - swing_lo) > 0.01 * swing_hi)
    add("warning", "unequal_chambers",
        fmt::format("the chambers' volume swings differ by {:.2f} % ({:.4g} to {:.4g} mm³): the rotors are not alike "
                    "tooth to tooth (profile errors, or centring errors if intended)",
                    100 * (swing_hi - swing_lo) / swing_hi, swing_lo, swing_hi));
  if (a.kinematic_flow_irregularity > 0.5)
    add("warning", "irregular_flow",
        fmt::format("the kinematic flow irregularity is {:.3g} (a gerotor gives about 0.05-0.2): the volume curves have "
                    "spikes; check for rotors that touch or chambers that collapse",
                    a.kinematic_flow_irregularity));
}

}  // namespace

namespace {

// Each chamber's volume extremes and where they are; the displacement from their swings.
void add_chamber_volumes(Audit& a, const table::Table& t, int zi) {
  const auto& volume = t.column("volume").data;
  const std::size_t n = t.angle.values.size();
  double swing_sum = 0;
  for (int k = 0; k < t.chambers; ++k) {
    ChamberAudit c{k, 1e300, -1e300, 0, 0};
    for (std::size_t j = 0; j < n; ++j) {
      const double v = volume[t.index(0, j, k)];
      if (v < c.volume_min_mm3) c.volume_min_mm3 = v, c.angle_at_min_deg = t.angle.values[j];
      if (v > c.volume_max_mm3) c.volume_max_mm3 = v, c.angle_at_max_deg = t.angle.values[j];
    }
    swing_sum += c.volume_max_mm3 - c.volume_min_mm3;
    a.chambers.push_back(c);
  }
  a.displacement_cm3_per_rev = swing_sum * zi / t.chambers / 1000.0;
}

// The kinematic flow's irregularity, the sum of the volumes, the largest port areas, the tip
// gaps' range, and how well dV/dangle integrates to the volumes (trapezoids between angles).
void add_flow_and_gaps(Audit& a, const table::Table& t, double mean_swing) {
  const auto& volume = t.column("volume").data;
  const auto& dvolume = t.column("dvolume_dangle").data;
  const auto& area_s = t.column("area_suction").data;
  const auto& area_d = t.column("area_delivery").data;
  const auto& gap = t.column("gap_height").data;
  const std::size_t n = t.angle.values.size();
  const double step = t.angle.period / static_cast<double>(n);
  std::vector<double> q(n, 0.0), total(n, 0.0);
  a.gap_height_min_mm = 1e300, a.gap_height_max_mm = -1e300;
  double residual = 0;
  for (std::size_t j = 0; j < n; ++j)
    for (int k = 0; k < t.chambers; ++k) {
      const std::size_t i = t.index(0, j, k), next = t.index(0, (j + 1) % n, k);
      q[j] += std::max(0.0, -dvolume[i]);
      total[j] += volume[i];
      a.port_area_max_mm2[0] = std::max(a.port_area_max_mm2[0], area_s[i]);
      a.port_area_max_mm2[1] = std::max(a.port_area_max_mm2[1], area_d[i]);
      a.gap_height_min_mm = std::min(a.gap_height_min_mm, gap[i]);
      a.gap_height_max_mm = std::max(a.gap_height_max_mm, gap[i]);
      if (j + 1 < n)  // the wrap-around may differ for a non-periodic CAD inner rotor
        residual = std::max(residual, std::abs(volume[next] - volume[i] - 0.5 * step * (dvolume[i] + dvolume[next])));
    }
  a.volume_continuity_residual = mean_swing > 0 ? residual / mean_swing : 0;
  const auto [qmin, qmax] = std::minmax_element(q.begin(), q.end());
  double qmean = 0;
  for (double v : q) qmean += v / static_cast<double>(n);
  a.kinematic_flow_irregularity = qmean > 0 ? (*qmax - *qmin) / qmean : 0;
  const auto [tmin, tmax] = std::minmax_element(total.begin(), total.end());
  a.volume_sum_variation_mm3 = *tmax - *tmin;
}

// Timing faults as angle ranges per DC: open to both ports, or trapped (open to neither) while
// its volume changes by more than 0.1 % of the mean swing.
void add_timing_faults(Audit& a, const table::Table& t, double mean_swing) {
  const auto& volume = t.column("volume").data;
  const auto& area_s = t.column("area_suction").data;
  const auto& area_d = t.column("area_delivery").data;
  const std::size_t n = t.angle.values.size();
  const double trapped_threshold = 1e-3 * mean_swing;
  for (int k = 0; k < t.chambers; ++k) {
    for (int kind = 0; kind < 2; ++kind) {
      auto flagged = [&](std::size_t j) {
        const std::size_t i = t.index(0, j, k);
        return kind == 0 ? (area_s[i] > 0 && area_d[i] > 0) : (area_s[i] <= 0 && area_d[i] <= 0);
      };
      std::size_t j = 0;
      while (j < n) {
        if (!flagged(j)) {
          ++j;
          continue;
        }
        const std::size_t start = j;
        double worst = 0, v0 = volume[t.index(0, j, k)], vmin = v0, vmax = v0;
        for (; j < n && flagged(j); ++j) {
          const std::size_t i = t.index(0, j, k);
          worst = std::max(worst, std::min(area_s[i], area_d[i]));
          vmin = std::min(vmin, volume[i]), vmax = std::max(vmax, volume[i]);
        }
        TimingFault f{k, kind == 0 ? "open_to_both_ports" : "trapped", t.angle.values[start], t.angle.values[j - 1], worst};
        if (kind == 1) f.worst = vmax - vmin;
        if (kind == 0 || f.worst > trapped_threshold) a.faults.push_back(f);
      }
    }
  }
}

}  // namespace

Audit audit_table(const table::Table& t) {
  Audit a;
  const json info = json::parse(t.header_json);
  const int zi = info.at("pump").at("inner_teeth").get<int>();
  if (const table::Column* contact = t.find_column("contact_rotation"))
    for (std::size_t j = 0; j < t.angle.values.size(); ++j) {
      a.angle_deg.push_back(t.angle.values[j]);
      a.contact_rotation_deg.push_back(contact->data[t.index(0, j, 0)]);
    }
  add_chamber_volumes(a, t, zi);
  double swing_sum = 0;
  for (const ChamberAudit& c : a.chambers) swing_sum += c.volume_max_mm3 - c.volume_min_mm3;
  const double mean_swing = swing_sum / t.chambers;
  add_flow_and_gaps(a, t, mean_swing);
  add_timing_faults(a, t, mean_swing);
  add_design_rule_findings(a, t);
  return a;
}

bool Audit::has_errors() const {
  return std::any_of(findings.begin(), findings.end(), [](const Finding& f) { return f.severity == "error"; });
}
bool Audit::has_warnings() const {
  return std::any_of(findings.begin(), findings.end(), [](const Finding& f) { return f.severity == "warning"; });
}

std::string audit_json(const Audit& a, const Pump* pump, const std::vector<std::string>& found_placements) {
  json j;
  j["displacement_cm3_per_rev"] = a.displacement_cm3_per_rev;
  j["kinematic_flow_irregularity"] = a.kinematic_flow_irregularity;
  j["port_area_max_mm2"] = {{"suction", a.port_area_max_mm2[0]}, {"delivery", a.port_area_max_mm2[1]}};
  j["min_tip_gap_um"] = a.gap_height_min_mm * 1e3;
  j["max_tip_gap_um"] = a.gap_height_max_mm * 1e3;
  j["volume_continuity_residual"] = a.volume_continuity_residual;
  j["volume_sum_variation_mm3"] = a.volume_sum_variation_mm3;
  j["chambers"] = json::array();
  for (const auto& c : a.chambers)
    j["chambers"].push_back({{"dc", c.dc},
                             {"volume_min_mm3", c.volume_min_mm3},
                             {"volume_max_mm3", c.volume_max_mm3},
                             {"angle_at_min_deg", c.angle_at_min_deg},
                             {"angle_at_max_deg", c.angle_at_max_deg}});
  j["found_placements"] = found_placements;
  j["findings"] = json::array();
  for (const Finding& f : a.findings)
    j["findings"].push_back({{"severity", f.severity}, {"rule", f.rule}, {"message", f.message}});
  j["contact_rotation"] = {{"angle_deg", a.angle_deg}, {"rotation_deg", a.contact_rotation_deg}};
  j["timing_faults"] = json::array();
  for (const auto& f : a.faults)
    j["timing_faults"].push_back({{"dc", f.dc},
                                  {"kind", f.kind},
                                  {"from_deg", f.from_deg},
                                  {"to_deg", f.to_deg},
                                  {f.kind == "trapped" ? "volume_change_mm3" : "smaller_port_area_max_mm2", f.worst}});
  if (pump) {
    const PumpDesign& d = pump->design();
    auto profile = [](const Profile& p) {
      double rmin = 1e300, rmax = 0;
      for (Vec2 v : p.points) rmin = std::min(rmin, norm(v)), rmax = std::max(rmax, norm(v));
      return json{{"source", p.source},     {"points", p.points.size()}, {"area_mm2", signed_area(p.points)},
                  {"perimeter_mm", perimeter(p.points)}, {"radius_min_mm", rmin}, {"radius_max_mm", rmax},
                  {"closed_simple_ccw", true}};
    };
    j["profiles"] = {{"inner_rotor", profile(d.inner)},
                     {"outer_rotor", profile(d.outer)},
                     {"suction_port", profile(d.suction)},
                     {"delivery_port", profile(d.delivery)}};
    j["profiles"]["note_radius"] = "rotor radii about the rotor axis; port radii about the housing origin";
    const Snapshot s = pump->seals(0.0);
    j["seals_at_0_deg"] = json::array();
    for (std::size_t k = 0; k < s.seals.size(); ++k)
      j["seals_at_0_deg"].push_back({{"tooth", k},
                                     {"outer_point_mm", {s.seals[k].outer_point.x, s.seals[k].outer_point.y}},
                                     {"inner_point_mm", {s.seals[k].inner_point.x, s.seals[k].inner_point.y}},
                                     {"gap_mm", s.seals[k].gap_mm}});
    j["contact_rotation_at_0_deg"] = s.contact_rotation_deg;
    j["outer_tooth_angles_deg"] = pump->outer_tooth_angles_deg();
  }
  return j.dump(2);
}

std::string audit_text(const Audit& a, const std::vector<std::string>& found_placements) {
  std::string s;
  for (const auto& line : found_placements) s += fmt::format("found (pin it in the case file): {}\n", line);
  s += fmt::format("displacement            {:.4f} cm³/rev\n", a.displacement_cm3_per_rev);
  s += fmt::format("kinematic irregularity  {:.4f} (q_max - q_min) / q_mean\n", a.kinematic_flow_irregularity);
  s += fmt::format("max port area           suction {:.3f} mm², delivery {:.3f} mm²\n", a.port_area_max_mm2[0],
                   a.port_area_max_mm2[1]);
  s += fmt::format("tip gap h_t             {:.2f} .. {:.2f} µm\n", a.gap_height_min_mm * 1e3, a.gap_height_max_mm * 1e3);
  s += fmt::format("volume continuity       {:.2e} (residual / swing)\n", a.volume_continuity_residual);
  s += fmt::format("sum of DC volumes       varies by {:.3e} mm³ over the revolution\n", a.volume_sum_variation_mm3);
  for (const auto& c : a.chambers)
    s += fmt::format("DC {}: V_min {:9.3f} mm³ at {:7.2f} deg, V_max {:9.3f} mm³ at {:7.2f} deg\n", c.dc,
                     c.volume_min_mm3, c.angle_at_min_deg, c.volume_max_mm3, c.angle_at_max_deg);
  if (!a.contact_rotation_deg.empty()) {
    const auto [lo, hi] = std::minmax_element(a.contact_rotation_deg.begin(), a.contact_rotation_deg.end());
    s += fmt::format("contact rotation        {:.5f} .. {:.5f} deg (at {:.2f} and {:.2f} deg shaft angle)\n", *lo, *hi,
                     a.angle_deg[lo - a.contact_rotation_deg.begin()], a.angle_deg[hi - a.contact_rotation_deg.begin()]);
  }
  for (const Finding& f : a.findings) s += fmt::format("{}: {} ({})\n", f.severity, f.message, f.rule);
  if (a.faults.empty()) s += "port timing: no DC is open to both ports or trapped\n";
  return s;
}

}  // namespace gerosim::geometry
