#include "gerosim/geometry/profile.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "exact.hpp"
#include "gerosim/core/error.hpp"

namespace gerosim::geometry {

double signed_area(const std::vector<Vec2>& polygon) {
  double twice = 0;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) twice += cross(polygon[i], polygon[(i + 1) % n]);
  return 0.5 * twice;
}

double perimeter(const std::vector<Vec2>& polygon) {
  double length = 0;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) length += norm(polygon[(i + 1) % n] - polygon[i]);
  return length;
}

bool contains(const std::vector<Vec2>& polygon, Vec2 p) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2 a = polygon[i], b = polygon[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x)
      inside = !inside;
  }
  return inside;
}

Profile offset(const Profile& profile, double distance_mm) {
  Profile out{{}, fmt::format("{} offset by {} mm", profile.source, distance_mm)};
  const std::size_t n = profile.points.size();
  out.points.reserve(n);
  const double orientation = signed_area(profile.points) >= 0 ? 1.0 : -1.0;
  auto outward_normal = [&](Vec2 a, Vec2 b) {  // right of the edge for a CCW polygon
    const Vec2 d = b - a;
    return orientation * Vec2{d.y, -d.x} * (1.0 / norm(d));
  };
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 prev = profile.points[(i + n - 1) % n], here = profile.points[i], next = profile.points[(i + 1) % n];
    const Vec2 n1 = outward_normal(prev, here), n2 = outward_normal(here, next);
    const Vec2 bisector = n1 + n2;
    const double length = norm(bisector);
    // 1 + cos(turn) = |n1 + n2|^2 / 2; a cusp (turn near 180 deg) cannot be offset this way.
    if (length < 1e-3) throw GeometryError(fmt::format("{}: cannot offset the cusp at point {} ({}, {})", profile.source, i, here.x, here.y));
    const Vec2 direction = bisector * (1.0 / length);
    out.points.push_back(here + direction * (distance_mm / dot(direction, n1)));
  }
  return out;
}

std::vector<Vec2> transformed(const std::vector<Vec2>& points, const Pose& pose) {
  std::vector<Vec2> out;
  out.reserve(points.size());
  for (Vec2 p : points) out.push_back(pose.apply(p));
  return out;
}

std::string describe_crossing(const std::vector<Vec2>& pts) {
  const std::size_t n = pts.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      const Vec2 a = pts[i], b = pts[(i + 1) % n], c = pts[j], d = pts[(j + 1) % n];
      const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
      const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
      if (((d1 > 0) != (d2 > 0) || d1 == 0 || d2 == 0) && ((d3 > 0) != (d4 > 0) || d3 == 0 || d4 == 0) &&
          std::min(a.x, b.x) <= std::max(c.x, d.x) && std::min(c.x, d.x) <= std::max(a.x, b.x) &&
          std::min(a.y, b.y) <= std::max(c.y, d.y) && std::min(c.y, d.y) <= std::max(a.y, b.y)) {
        const double u = d1 == d2 ? 0 : d1 / (d1 - d2);
        const Vec2 x = c + u * (d - c);
        return fmt::format("segment {} ({:.4f}, {:.4f})-({:.4f}, {:.4f}) crosses segment {} near "
                           "({:.4f}, {:.4f}) mm",
                           i, a.x, a.y, b.x, b.y, j, x.x, x.y);
      }
    }
  return "it touches itself";
}

std::vector<std::string> profile_problems(const Profile& profile) {
  std::vector<std::string> problems;
  const auto& pts = profile.points;
  if (pts.size() < 3) {
    problems.push_back(fmt::format("has {} points, at least 3 are needed", pts.size()));
    return problems;
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!std::isfinite(pts[i].x) || !std::isfinite(pts[i].y)) {
      problems.push_back(fmt::format("point {} is not finite", i));
      return problems;
    }
    if (pts[i] == pts[(i + 1) % pts.size()])
      problems.push_back(fmt::format("point {} ({}, {}) repeats the next one", i, pts[i].x, pts[i].y));
  }
  if (!problems.empty()) return problems;
  const double area = signed_area(pts);
  if (!(std::abs(area) > 0)) problems.push_back("encloses zero area");
  if (!exact::is_simple(pts))
    problems.push_back("is not simple (self-intersecting): " + describe_crossing(pts));
  return problems;
}

Profile validated(Profile profile, const std::string& what) {
  auto& pts = profile.points;
  // CAD exports often repeat the first point at the end, or emit zero-length segments.
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  while (pts.size() > 1 && pts.front() == pts.back()) pts.pop_back();
  if (signed_area(pts) < 0) std::reverse(pts.begin(), pts.end());
  if (auto problems = profile_problems(profile); !problems.empty()) {
    std::string message = fmt::format("{}: the {} profile ({} points) is unusable:",
                                      profile.source.empty() ? "<memory>" : profile.source, what,
                                      pts.size());
    for (const auto& p : problems) message += "\n  - " + p;
    throw InputError(message);
  }
  return profile;
}

}  // namespace gerosim::geometry
