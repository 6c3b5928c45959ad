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
/// The rotation's cosine and sine are kept: a snapshot maps outline points between the frames
/// hundreds of thousands of times, and recomputing them took 8 % of a stack-up sample.
struct Pose {
  Vec2 origin;
  Pose() = default;
  Pose(Vec2 origin_mm, double angle_rad) : origin(origin_mm), angle_(angle_rad), cos_(std::cos(angle_rad)), sin_(std::sin(angle_rad)) {}
  double angle_rad() const { return angle_; }
  Vec2 apply(Vec2 p) const { return origin + Vec2{cos_ * p.x - sin_ * p.y, sin_ * p.x + cos_ * p.y}; }
  Vec2 inverse(Vec2 p) const {
    const Vec2 d = p - origin;
    return {cos_ * d.x + sin_ * d.y, cos_ * d.y - sin_ * d.x};
  }

private:
  double angle_ = 0, cos_ = 1, sin_ = 0;
};

}  // namespace gerosim::geometry
