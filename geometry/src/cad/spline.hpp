#pragma once
// Tessellation of DXF SPLINE entities: NURBS by knots, weights and control points (de Boor on
// homogeneous coordinates), or a cubic through fit points when only those are given.
#include <cstddef>
#include <string>
#include <vector>

#include "gerosim/geometry/vec2.hpp"

namespace gerosim::geometry {

struct SplineInput {
  int degree = 3;
  std::vector<double> knots;
  std::vector<Vec2> control_points;
  std::vector<double> weights;  ///< one per control point (empty: all 1)
  std::vector<Vec2> fit_points;
};

/// Points along the curve from its start to its end (both included), about `resolution` apart
/// along the control polygon (fit points: along the chords). Takes at most `budget` points and
/// lowers it by the number used. Throws InputError (prefixed with `where`) for an inconsistent
/// spline: knot count != control points + degree + 1, decreasing knots, weights <= 0, degree
/// outside 1..11, non-finite values, or more points than the budget.
std::vector<Vec2> tessellate_spline(const SplineInput& spline, double resolution, std::size_t& budget,
                                    const std::string& where);

}  // namespace gerosim::geometry
