#pragma once
// Plain 2-D vector for profile arithmetic (millimetres unless a name says otherwise).
#include <algorithm>
#include <cmath>

namespace gerosim::geometry {

struct Vec2 {
  double x = 0, y = 0;
  friend Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
  friend Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
  friend Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
  friend Vec2 operator*(Vec2 a, double s) { return {s * a.x, s * a.y}; }
  friend bool operator==(Vec2 a, Vec2 b) = default;
};

inline double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
// Not std::hypot: its overflow care costs 10 % of a snapshot, and no length here nears 1e154 mm.
inline double norm(Vec2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }
inline double norm2(Vec2 a) { return a.x * a.x + a.y * a.y; }
inline Vec2 perp(Vec2 a) { return {-a.y, a.x}; }  ///< rotated +90 degrees
/// The point of the segment from a to b nearest to p (a itself for a zero-length segment).
inline Vec2 closest_on_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double t = norm2(ab) > 0 ? std::clamp(dot(p - a, ab) / norm2(ab), 0.0, 1.0) : 0.0;
  return a + t * ab;
}
inline Vec2 rotate(Vec2 a, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return {c * a.x - s * a.y, s * a.x + c * a.y};
}

/// Rigid motion p -> origin + R(angle) p, the placement of a rotor frame in the housing frame.
struct Pose {
  Vec2 origin;
  double angle_rad = 0;
  Vec2 apply(Vec2 p) const { return origin + rotate(p, angle_rad); }
  Vec2 inverse(Vec2 p) const { return rotate(p - origin, -angle_rad); }
};

}  // namespace gerosim::geometry
