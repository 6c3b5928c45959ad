#pragma once
// The two rotors as solid bodies at one angle, for pictures (rotors.svg) and ParaView (VTK): the
// inner rotor's outline with its bore, the outer rotor as a ring from its working outline out to
// its outside (the faces' rim, else a little beyond its largest radius: the case gives none).
#include <cmath>
#include <vector>

#include "gerosim/geometry/pump.hpp"

namespace gerosim::geometry {

struct RotorBodies {
  std::vector<Vec2> inner, bore;  ///< bore empty without one
  std::vector<Vec2> rim, outer;   ///< the ring's outside and its working outline (the hole)
};

inline std::vector<Vec2> circle_points(Vec2 centre, double radius) {
  std::vector<Vec2> c;
  for (int j = 0; j < 180; ++j) c.push_back(centre + radius * Vec2{std::cos(j * M_PI / 90), std::sin(j * M_PI / 90)});
  return c;
}

inline RotorBodies rotor_bodies(const PumpDesign& design, const Snapshot& s) {
  double outer_max = 0;
  for (Vec2 p : design.outer.points) outer_max = std::max(outer_max, norm(p));
  const double rim = design.faces && design.faces->rim_radius_mm > 0 ? design.faces->rim_radius_mm : 1.12 * outer_max;
  RotorBodies b;
  b.inner = transformed(design.inner.points, s.inner_pose);
  if (design.faces && design.faces->bore_radius_mm > 0) b.bore = circle_points(s.inner_pose.origin, design.faces->bore_radius_mm);
  b.rim = circle_points(s.outer_pose.origin, rim);
  b.outer = transformed(design.outer.points, s.outer_pose);
  return b;
}

}  // namespace gerosim::geometry
