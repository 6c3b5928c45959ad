#include "gerosim/geometry/generator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gerosim/core/error.hpp"
#include "gerosim/core/ranges.hpp"

namespace gerosim::geometry {

namespace {
constexpr double pi = std::numbers::pi;
// Points one generated outline may have (0.1 mm on a 130 mm outline is 8 000; 500 000 is the
// DXF reader's budget for a whole file).
constexpr double max_outline_points = double(caps::generated_outline_points);

void require(bool ok, const std::string& message) {
  if (!ok) throw InputError("gerotor parameters: " + message);
}

// Points on a circular arc from angle a0 to a1 (either direction), without the end point.
void append_arc(std::vector<Vec2>& out, Vec2 centre, double radius, double a0, double a1,
                double spacing) {
  const int n = std::max(2, static_cast<int>(std::ceil(std::abs(a1 - a0) * radius / spacing)));
  for (int i = 0; i < n; ++i) {
    const double a = a0 + (a1 - a0) * i / n;
    out.push_back(centre + radius * Vec2{std::cos(a), std::sin(a)});
  }
}

// Copies one angular period of points to all z periods so that the profile is symmetric to
// round-off: chambers at nominal placement must be exact copies of one another.
std::vector<Vec2> replicate(const std::vector<Vec2>& period, int z) {
  std::vector<Vec2> all;
  all.reserve(period.size() * z);
  for (int k = 0; k < z; ++k)
    for (Vec2 p : period) all.push_back(rotate(p, 2 * pi * k / z));
  return all;
}
}  // namespace

void GerotorParameters::check() const {
  require(inner_teeth >= 3 && inner_teeth <= 40,
          fmt::format("inner_teeth = {} must be between 3 and 40", inner_teeth));
  for (const auto& [name, value] : {std::pair{"eccentricity_mm", eccentricity_mm}, std::pair{"arc_radius_mm", arc_radius_mm},
                                    std::pair{"arc_centre_radius_mm", arc_centre_radius_mm},
                                    std::pair{"root_radius_mm", root_radius_mm}, std::pair{"width_mm", width_mm},
                                    std::pair{"tip_clearance_mm", tip_clearance_mm}, std::pair{"resolution_mm", resolution_mm}})
    require(std::isfinite(value) && std::abs(value) <= 1e4,
            fmt::format("{} = {}: expected a finite length of at most 10000 mm", name, value));
  require(ranges::rotor_width_mm.contains(width_mm),
          fmt::format("width_mm = {}: expected a rotor width {} mm", width_mm, ranges::rotor_width_mm.text()));
  require(eccentricity_mm > 0, fmt::format("eccentricity_mm = {} must be > 0", eccentricity_mm));
  require(arc_radius_mm > 0, fmt::format("arc_radius_mm = {} must be > 0", arc_radius_mm));
  require(width_mm > 0, fmt::format("width_mm = {} must be > 0", width_mm));
  require(tip_clearance_mm >= 0, fmt::format("tip_clearance_mm = {} must be >= 0", tip_clearance_mm));
  require(resolution_mm > 0 && resolution_mm < arc_radius_mm,
          fmt::format("resolution_mm = {} must be > 0 and below the arc radius", resolution_mm));
  // The outer outline is about 2 pi (R + r) long, the inner one shorter: the point count is
  // capped before anything is allocated (1e-6 mm asked for gigabytes).
  const double points = 2 * pi * (arc_centre_radius_mm + arc_radius_mm) / resolution_mm;
  require(points <= max_outline_points,
          fmt::format("resolution_mm = {} makes about {:.3g} points per outline, more than the {} allowed: choose at least "
                      "{:.2g} mm",
                      resolution_mm, points, max_outline_points,
                      2 * pi * (arc_centre_radius_mm + arc_radius_mm) / max_outline_points));
  const int zo = inner_teeth + 1;
  require(arc_centre_radius_mm > zo * eccentricity_mm,
          fmt::format("arc_centre_radius_mm = {} must exceed z_o * e = {} (else the arc-centre "
                      "locus loops)", arc_centre_radius_mm, zo * eccentricity_mm));
  require(root_radius_mm > arc_centre_radius_mm - arc_radius_mm &&
              root_radius_mm < arc_centre_radius_mm + arc_radius_mm,
          fmt::format("root_radius_mm = {} must lie between R - r = {} and R + r = {} so that the "
                      "pockets cut the tooth circles",
                      root_radius_mm, arc_centre_radius_mm - arc_radius_mm,
                      arc_centre_radius_mm + arc_radius_mm));
  // Neighbouring tooth circles must not overlap inside the pocket circle.
  require(2 * arc_centre_radius_mm * std::sin(pi / zo) > 2 * arc_radius_mm,
          "arc_radius_mm is too large: neighbouring outer teeth overlap");
  // Design rules (docs/case-file.md): parameter sets that make no working pump.
  const double R = arc_centre_radius_mm, e = eccentricity_mm, offset = arc_radius_mm + tip_clearance_mm;
  // Undercut: the inner profile is the arc-centre locus offset inward by r + c; at the lobe tips
  // the locus curves with radius (R + z_o e)^2 / (R + z_o^2 e), and a larger offset folds the
  // profile onto itself.
  const double tip_curvature_radius = (R + zo * e) * (R + zo * e) / (R + zo * zo * e);
  require(offset < tip_curvature_radius,
          fmt::format("undercut: arc_radius_mm + tip_clearance_mm = {} mm exceeds the {:.4g} mm radius of curvature of "
                      "the arc-centre locus at the inner lobe tips, so the inner profile folds onto itself; lower "
                      "arc_radius_mm or eccentricity_mm, or raise arc_centre_radius_mm",
                      offset, tip_curvature_radius));
  // The inner lobe tips sweep a circle of radius R + 2e - r - c about the outer centre: the pocket
  // must clear it by at least the tip clearance, or the tips seal (or rub) on the pockets.
  const double lobe_tip_sweep = R + 2 * e - offset;
  require(root_radius_mm >= lobe_tip_sweep + tip_clearance_mm,
          fmt::format("the inner lobe tips reach {:.4g} mm from the outer centre, so root_radius_mm = {} leaves them {:.4g} "
                      "mm from the pockets, less than the tip clearance {}: raise root_radius_mm to at least {:.4g} mm or "
                      "lower eccentricity_mm",
                      lobe_tip_sweep, root_radius_mm, root_radius_mm - lobe_tip_sweep, tip_clearance_mm,
                      lobe_tip_sweep + tip_clearance_mm));
  require(tip_clearance_mm > 0,
          "tip_clearance_mm = 0 makes rotors that touch along their whole contact line: no chambers between them can "
          "be sealed apart, and no real pump is made so; give the clearance (e.g. 0.03)");
}

Vec2 arc_centre_locus(const GerotorParameters& p, double t) {
  const int zo = p.inner_teeth + 1;
  return {p.arc_centre_radius_mm * std::cos(t) - p.eccentricity_mm * std::cos(zo * t),
          p.arc_centre_radius_mm * std::sin(t) - p.eccentricity_mm * std::sin(zo * t)};
}

Vec2 arc_centre_locus_derivative(const GerotorParameters& p, double t) {
  const int zo = p.inner_teeth + 1;
  return {-p.arc_centre_radius_mm * std::sin(t) + zo * p.eccentricity_mm * std::sin(zo * t),
          p.arc_centre_radius_mm * std::cos(t) - zo * p.eccentricity_mm * std::cos(zo * t)};
}

GerotorProfiles generate_rotors(const GerotorParameters& p) {
  p.check();
  const int zi = p.inner_teeth, zo = zi + 1;
  const double r = p.arc_radius_mm, R = p.arc_centre_radius_mm;

  // Inner rotor: offset of the arc-centre locus, one lobe period t in [-pi/zi, pi/zi).
  // The locus is z_i-periodic: P(t + 2 pi/z_i) = R(2 pi/z_i) P(t).
  const double offset = r + p.tip_clearance_mm;
  std::vector<Vec2> dense;
  const int oversample = 64;
  const double lobe_length_estimate = 2 * pi * (R + p.eccentricity_mm) / zi;
  const int n_dense = oversample * std::max(8, static_cast<int>(lobe_length_estimate / p.resolution_mm));
  for (int i = 0; i <= n_dense; ++i) {
    const double t = -pi / zi + 2 * pi / zi * i / n_dense;
    const Vec2 d = arc_centre_locus_derivative(p, t);
    const Vec2 outward = Vec2{d.y, -d.x} * (1.0 / norm(d));
    dense.push_back(arc_centre_locus(p, t) - offset * outward);
  }
  // Resample the lobe uniformly in arc length.
  std::vector<double> s(dense.size(), 0.0);
  for (std::size_t i = 1; i < dense.size(); ++i) s[i] = s[i - 1] + norm(dense[i] - dense[i - 1]);
  const int n_lobe = std::max(8, static_cast<int>(std::ceil(s.back() / p.resolution_mm)));
  std::vector<Vec2> inner_period;
  std::size_t j = 0;
  for (int i = 0; i < n_lobe; ++i) {
    const double target = s.back() * i / n_lobe;
    while (j + 1 < dense.size() && s[j + 1] < target) ++j;
    const double u = (target - s[j]) / std::max(s[j + 1] - s[j], 1e-300);
    inner_period.push_back(dense[j] + u * (dense[j + 1] - dense[j]));
  }

  GerotorProfiles out;
  out.inner = validated({replicate(inner_period, zi), "generator"}, "inner rotor");
  out.outer = pin_ring_outline(zo, r, R, p.root_radius_mm, p.resolution_mm);
  return out;
}

Profile pin_ring_outline(int count, double pin_radius_mm, double circle_radius_mm, double bore_radius_mm,
                         double resolution_mm) {
  const double r = pin_radius_mm, R = circle_radius_mm, bore = bore_radius_mm;
  require(count >= 4 && count <= 41, fmt::format("pin count {} must be between 4 and 41", count));
  require(r > 0 && R > 0 && resolution_mm > 0 && resolution_mm < r,
          fmt::format("pins: radius {} mm and circle radius {} mm must be > 0, resolution {} mm between 0 and the "
                      "pin radius", r, R, resolution_mm));
  require(bore > R - r && bore < R + r,
          fmt::format("pins: bore radius {} mm must lie between R - r = {} and R + r = {} mm so that the bore cuts "
                      "the pin circles", bore, R - r, R + r));
  require(2 * R * std::sin(pi / count) > 2 * r,
          fmt::format("pins: {} pins of radius {} mm on a {} mm circle overlap", count, r, R));
  // One period centred on pin 0 (on +x): bore arc, pin arc, bore arc. The pin arc is the part of
  // the pin circle inside the bore: angles pi +- alpha_max about the pin centre.
  const double cos_alpha = (R * R + r * r - bore * bore) / (2 * R * r);
  const double alpha_max = std::acos(std::clamp(cos_alpha, -1.0, 1.0));
  const Vec2 centre{R, 0};
  const Vec2 arc_end = centre + r * Vec2{std::cos(pi - alpha_max), std::sin(pi - alpha_max)};
  const double beta = std::atan2(arc_end.y, arc_end.x);  // polar angle of the pin/bore junction
  std::vector<Vec2> period;
  append_arc(period, {0, 0}, bore, -pi / count, -beta, resolution_mm);
  // Pin arc traversed clockwise about its centre, i.e. counter-clockwise along the outline.
  append_arc(period, centre, r, pi + alpha_max, pi - alpha_max, resolution_mm);
  append_arc(period, {0, 0}, bore, beta, pi / count, resolution_mm);
  return validated({replicate(period, count), "generator"}, "outer rotor");
}

PortProfiles generate_ports(const GerotorParameters& p, const PortParameters& ports) {
  p.check();
  const double r_in = (p.arc_centre_radius_mm - p.eccentricity_mm - p.arc_radius_mm) + ports.inner_margin_mm;
  const double r_out = p.root_radius_mm - ports.outer_margin_mm;
  const Vec2 inner_centre{p.eccentricity_mm, 0};
  auto kidney = [&](double from_deg, double to_deg, const char* name) {
    const double a0 = from_deg * pi / 180, a1 = to_deg * pi / 180;
    // Outer circle (about the origin) counter-clockwise from a0 to a1, then back along the inner
    // circle (about the inner-rotor centre) between the points where the limiting rays cross it.
    std::vector<Vec2> pts;
    const int n_out = std::max(8, static_cast<int>(std::ceil((a1 - a0) * r_out / p.resolution_mm)));
    for (int i = 0; i <= n_out; ++i) {
      const double a = a0 + (a1 - a0) * i / n_out;
      pts.push_back(r_out * Vec2{std::cos(a), std::sin(a)});
    }
    // Ray from the origin at angle a meets the inner circle at distance s: |s u - c| = r_in.
    auto on_inner = [&](double a) {
      const Vec2 u{std::cos(a), std::sin(a)};
      const double b = dot(u, inner_centre);
      const double s = b + std::sqrt(b * b - norm2(inner_centre) + r_in * r_in);
      const Vec2 q = s * u - inner_centre;
      return std::atan2(q.y, q.x);
    };
    double b1 = on_inner(a1), b0 = on_inner(a0);
    if (b0 > b1) b0 -= 2 * pi;
    const int n_in = std::max(8, static_cast<int>(std::ceil((b1 - b0) * r_in / p.resolution_mm)));
    for (int i = 0; i <= n_in; ++i) {
      const double b = b1 + (b0 - b1) * i / n_in;
      pts.push_back(inner_centre + r_in * Vec2{std::cos(b), std::sin(b)});
    }
    return validated({pts, fmt::format("generator ({} port)", name)}, fmt::format("{} port", name));
  };
  if (r_out <= r_in + p.eccentricity_mm)
    throw InputError(fmt::format("port parameters: kidney outer radius {} mm does not clear the "
                                 "inner radius {} mm plus eccentricity", r_out, r_in));
  return {kidney(ports.suction_from_deg, ports.suction_to_deg, "suction"),
          kidney(ports.delivery_from_deg, ports.delivery_to_deg, "delivery")};
}

}  // namespace gerosim::geometry
