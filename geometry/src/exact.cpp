#include "exact.hpp"

#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/Polygon_with_holes_2.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <optional>

namespace gerosim::geometry::exact {

namespace {
using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
using Epeck = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactPolygon = CGAL::Polygon_2<Epeck>;
using ExactPolygonWithHoles = CGAL::Polygon_with_holes_2<Epeck>;

ExactPolygon to_exact(const std::vector<Vec2>& points) {
  ExactPolygon polygon;
  for (Vec2 p : points) polygon.push_back(Epeck::Point_2(p.x, p.y));
  return polygon;
}

double boundary_length(const ExactPolygon& polygon) {
  double length = 0;
  for (auto edge = polygon.edges_begin(); edge != polygon.edges_end(); ++edge)
    length += std::sqrt(CGAL::to_double(edge->squared_length()));
  return length;
}


// Polar-angle range [lo, hi] (radians, hi - lo < 2 pi) that a polygon covers about the origin,
// by unwrapping the angle along its boundary; nullopt if it winds round the origin.
std::optional<std::pair<double, double>> angular_range(const std::vector<Vec2>& points) {
  double angle = std::atan2(points[0].y, points[0].x), lo = angle, hi = angle;
  for (std::size_t i = 1; i <= points.size(); ++i) {
    const Vec2 p = points[i % points.size()];
    double step = std::atan2(p.y, p.x) - angle;
    step -= 2 * M_PI * std::round(step / (2 * M_PI));
    angle += step;
    lo = std::min(lo, angle), hi = std::max(hi, angle);
  }
  if (std::abs(angle - std::atan2(points[0].y, points[0].x)) > 1.0 || hi - lo >= 2 * M_PI) return std::nullopt;
  return std::make_pair(lo, hi);
}

// True if two angular ranges cannot overlap (with a margin for the rounding of atan2). A polygon
// that does not wind round the origin lies in the cone of its angular range, so disjoint cones
// mean disjoint polygons: the exact boolean can be skipped.
bool cones_disjoint(std::pair<double, double> a, std::pair<double, double> b) {
  constexpr double margin = 1e-9;
  const double shift = 2 * M_PI * std::round(((a.first + a.second) - (b.first + b.second)) / (4 * M_PI));
  b.first += shift, b.second += shift;
  return a.second + margin < b.first || b.second + margin < a.first;
}
}  // namespace

bool is_simple(const std::vector<Vec2>& polygon) {
  std::vector<Epick::Point_2> points;
  points.reserve(polygon.size());
  for (Vec2 p : polygon) points.emplace_back(p.x, p.y);
  return points.size() >= 3 && CGAL::is_simple_2(points.begin(), points.end(), Epick());
}

struct Clipper::Impl {
  std::vector<ExactPolygon> fixed;
  std::vector<CGAL::Bbox_2> boxes;
  std::vector<std::optional<std::pair<double, double>>> cones;
};

Clipper::Clipper(const std::vector<std::vector<Vec2>>& fixed_polygons) : impl_(std::make_unique<Impl>()) {
  for (const auto& points : fixed_polygons) {
    impl_->fixed.push_back(to_exact(points));
    impl_->boxes.push_back(impl_->fixed.back().bbox());
    impl_->cones.push_back(angular_range(points));
  }
}
Clipper::~Clipper() = default;
Clipper::Clipper(Clipper&&) noexcept = default;

Overlap Clipper::intersect(std::size_t which, const std::vector<Vec2>& polygon) const {
  CGAL::Bbox_2 box;
  for (Vec2 p : polygon) box += CGAL::Bbox_2(p.x, p.y, p.x, p.y);
  if (!CGAL::do_overlap(box, impl_->boxes[which])) return {};
  if (impl_->cones[which]) {
    const auto cone = angular_range(polygon);
    if (cone && cones_disjoint(*cone, *impl_->cones[which])) return {};
  }
  std::vector<ExactPolygonWithHoles> pieces;
  CGAL::intersection(to_exact(polygon), impl_->fixed[which], std::back_inserter(pieces));
  Overlap overlap;
  for (const auto& piece : pieces) {
    overlap.area_mm2 += CGAL::to_double(piece.outer_boundary().area());
    overlap.perimeter_mm += boundary_length(piece.outer_boundary());
    for (auto hole = piece.holes_begin(); hole != piece.holes_end(); ++hole) {
      overlap.area_mm2 += CGAL::to_double(hole->area());  // holes are clockwise: negative area
      overlap.perimeter_mm += boundary_length(*hole);
    }
  }
  return overlap;
}

// The AABB tree is 3-D in CGAL 5.5; the polyline lives in the plane z = 0.
struct ClosestPoint::Impl {
  using Segment = Epick::Segment_3;
  using Primitive = CGAL::AABB_segment_primitive<Epick, std::vector<Segment>::const_iterator>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Epick, Primitive>>;
  std::vector<Segment> segments;
  Tree tree;
};

ClosestPoint::ClosestPoint(const std::vector<Vec2>& closed) : impl_(std::make_unique<Impl>()) {
  const std::size_t n = closed.size();
  impl_->segments.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = closed[i], b = closed[(i + 1) % n];
    impl_->segments.emplace_back(Epick::Point_3(a.x, a.y, 0), Epick::Point_3(b.x, b.y, 0));
  }
  impl_->tree.insert(impl_->segments.cbegin(), impl_->segments.cend());
  impl_->tree.build();
  impl_->tree.accelerate_distance_queries();
}
ClosestPoint::~ClosestPoint() = default;
ClosestPoint::ClosestPoint(ClosestPoint&&) noexcept = default;

ClosestPoint::Hit ClosestPoint::closest(Vec2 query) const {
  const Epick::Point_3 q(query.x, query.y, 0);
  const auto [point, primitive] = impl_->tree.closest_point_and_primitive(q);
  const std::size_t segment = static_cast<std::size_t>(primitive - impl_->segments.cbegin());
  const auto& s = impl_->segments[segment];
  const Vec2 a{s.source().x(), s.source().y()}, b{s.target().x(), s.target().y()};
  const Vec2 c{point.x(), point.y()};
  const double length2 = norm2(b - a);
  const double t = length2 > 0 ? std::clamp(dot(c - a, b - a) / length2, 0.0, 1.0) : 0.0;
  return {c, segment, t, norm(query - c)};
}

}  // namespace gerosim::geometry::exact
