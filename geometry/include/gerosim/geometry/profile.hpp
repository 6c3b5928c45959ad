#pragma once
// Closed planar profiles (rotor outlines, port kidneys) and their validation.
#include <string>
#include <vector>

#include "gerosim/geometry/vec2.hpp"

namespace gerosim::geometry {

/// A closed polygon, counter-clockwise, last point not repeated, in millimetres.
struct Profile {
  std::vector<Vec2> points;
  std::string source;  ///< where it came from, for error messages ("g78_inner.txt", "generator")
};

double signed_area(const std::vector<Vec2>& polygon);  ///< shoelace (paper eq. 1), > 0 if CCW
double perimeter(const std::vector<Vec2>& polygon);

/// Problems that make a profile unusable, one message each naming where (empty if valid):
/// too few points, repeated points, zero area, self-intersection (with the two segments and the
/// crossing point). Uses an O(n log n) sweep; exact orientation predicates.
std::vector<std::string> profile_problems(const Profile& profile);

/// Where a polygon that is not simple crosses itself, for error messages (O(n^2)).
std::string describe_crossing(const std::vector<Vec2>& polygon);

/// Removes a repeated closing point and consecutive duplicates, makes the profile CCW, then
/// throws InputError listing profile_problems() if any remain. `what` names the role
/// ("inner rotor") in the message.
Profile validated(Profile profile, const std::string& what);

/// True if p is strictly inside the polygon (even-odd rule).
bool contains(const std::vector<Vec2>& polygon, Vec2 p);

/// The profile offset by `distance_mm` along its outward normal (a CCW polygon grows for
/// distance > 0): each vertex moves along the bisector of its edge normals by distance / cos of
/// half the turn, so every edge moves parallel to itself by exactly `distance`. Meant for offsets
/// small against the edge length and the radius of curvature (manufacturing tolerances); the
/// caller validates the result (a large inward offset of a concave corner can self-intersect).
Profile offset(const Profile& profile, double distance_mm);
/// Profile moved by a rigid motion.
std::vector<Vec2> transformed(const std::vector<Vec2>& points, const Pose& pose);

}  // namespace gerosim::geometry
