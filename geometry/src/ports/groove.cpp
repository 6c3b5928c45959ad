// Relief grooves (pump.hpp Groove, docs/port-plate.md "Relief grooves"): their section law and a
// chamber's connection through one.
#include <algorithm>
#include <cmath>

#include "gerosim/geometry/profile.hpp"
#include "gerosim/geometry/pump.hpp"

namespace gerosim::geometry {

namespace {

// The centreline point at distance s from the kidney end.
Vec2 point_at(const std::vector<Vec2>& line, double s) {
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const double l = norm(line[i + 1] - line[i]);
    if (s <= l || i + 2 == line.size()) return line[i] + (l > 0 ? std::clamp(s / l, 0.0, 1.0) : 0.0) * (line[i + 1] - line[i]);
    s -= l;
  }
  return line.back();
}

}  // namespace

double Groove::length_mm() const {
  double l = 0;
  for (std::size_t i = 0; i + 1 < centreline.size(); ++i) l += norm(centreline[i + 1] - centreline[i]);
  return l;
}

double Groove::width_at(double s) const {
  const double l = length_mm();
  if (!(s >= 0 && s <= l)) return 0;
  return v_shaped && section_law_mm2.empty() ? width_mm * (1 - s / l) : width_mm;
}

double Groove::section_mm2(double s) const {
  const double l = length_mm();
  if (!(s >= 0 && s <= l)) return 0;
  if (!section_law_mm2.empty()) {
    const double x = s / l * static_cast<double>(section_law_mm2.size() - 1);
    const std::size_t i = std::min(static_cast<std::size_t>(x), section_law_mm2.size() - 2);
    return section_law_mm2[i] + (x - static_cast<double>(i)) * (section_law_mm2[i + 1] - section_law_mm2[i]);
  }
  if (!v_shaped) return width_mm * depth_mm;
  const double shrink = 1 - s / l;  // width and depth both shrink linearly: a triangle of w x h / 2
  return 0.5 * width_mm * depth_mm * shrink * shrink;
}

double Groove::wetted_perimeter_mm(double s) const {
  const double l = length_mm();
  if (!(s >= 0 && s <= l)) return 0;
  if (!section_law_mm2.empty()) return 2 * (width_mm + section_mm2(s) / width_mm);
  if (!v_shaped) return 2 * (width_mm + depth_mm);  // three walls and the rotor face over it
  const double shrink = 1 - s / l, w = width_mm * shrink, h = depth_mm * shrink;
  return w + 2 * std::hypot(0.5 * w, h);
}

std::vector<Vec2> Groove::outline() const {
  const double l = length_mm();
  std::vector<Vec2> left, right;
  double s = 0;
  for (std::size_t i = 0; i < centreline.size(); ++i) {
    if (i > 0) s += norm(centreline[i] - centreline[i - 1]);
    const Vec2 ahead = centreline[std::min(i + 1, centreline.size() - 1)] - centreline[i > 0 ? i - 1 : 0];
    const Vec2 n = perp(ahead) * (1.0 / norm(ahead));
    const double half = 0.5 * width_at(std::min(s, l));
    left.push_back(centreline[i] + half * n), right.push_back(centreline[i] - half * n);
  }
  std::vector<Vec2> out = right;  // along the right side to the tip, back along the left
  for (std::size_t i = left.size(); i-- > 0;)
    if (norm2(left[i] - out.back()) > 1e-18) out.push_back(left[i]);
  if (signed_area(out) < 0) std::reverse(out.begin(), out.end());
  return out;
}

GrooveConnection groove_connection(const Groove& g, const std::vector<Vec2>& chamber) {
  GrooveConnection c;
  const double l = g.length_mm();
  if (!(l > 0) || chamber.size() < 3) return c;
  // Samples at the centres of 96 equal pieces: the chamber's entry (the first piece inside it,
  // refined by bisection) and the plan overlap by the midpoint rule.
  constexpr int pieces = 96;
  const double ds = l / pieces;
  int first = -1;
  double plan = 0;
  for (int i = 0; i < pieces; ++i) {
    const double s = (i + 0.5) * ds;
    if (!contains(chamber, point_at(g.centreline, s))) continue;
    if (first < 0) first = i;
    plan += g.width_at(s) * ds;
  }
  if (first < 0) return c;
  double lo = first > 0 ? (first - 0.5) * ds : 0.0, hi = (first + 0.5) * ds;  // lo outside (or the kidney end), hi inside
  if (first == 0 && contains(chamber, point_at(g.centreline, 0.0))) hi = 0;
  for (int i = 0; i < 30 && hi > lo; ++i) {
    const double mid = 0.5 * (lo + hi);
    (contains(chamber, point_at(g.centreline, mid)) ? hi : lo) = mid;
  }
  c.entry_mm = hi;
  // The narrowest section between the kidney and the entry limits the flow from the kidney (for
  // the V and U shapes the one at the entry); the groove's open top inside the chamber is the
  // plan overlap.
  double narrowest = c.entry_mm;
  if (!g.section_law_mm2.empty()) {
    const double node = l / static_cast<double>(g.section_law_mm2.size() - 1);
    for (std::size_t i = 0; static_cast<double>(i) * node < c.entry_mm; ++i)
      if (g.section_mm2(static_cast<double>(i) * node) < g.section_mm2(narrowest)) narrowest = static_cast<double>(i) * node;
  }
  const double section = g.section_mm2(narrowest), perimeter = g.wetted_perimeter_mm(narrowest);
  c.area_mm2 = std::min(section, plan);
  c.dh_mm = perimeter > 0 ? 4 * section / perimeter : 0;
  if (!(c.area_mm2 > 0)) c = {};
  return c;
}

}  // namespace gerosim::geometry
