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
#include <cstdint>
#include <climits>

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

// Uniform grid of a fixed polygon's edges, for finding the edges near a query segment.
struct EdgeGrid {
  std::vector<Vec2> points;
  double x0 = 0, y0 = 0, cell = 1;
  int nx = 1, ny = 1;
  std::vector<std::vector<std::uint32_t>> cells;

  explicit EdgeGrid(const std::vector<Vec2>& polygon) : points(polygon) {
    CGAL::Bbox_2 box;
    for (Vec2 p : points) box += CGAL::Bbox_2(p.x, p.y, p.x, p.y);
    const double mean_edge = perimeter_of(points) / static_cast<double>(points.size());
    cell = std::max(2 * mean_edge, 1e-9 * std::max(box.xmax() - box.xmin(), box.ymax() - box.ymin()));
    x0 = box.xmin(), y0 = box.ymin();
    nx = std::clamp(static_cast<int>((box.xmax() - x0) / cell) + 1, 1, 4096);
    ny = std::clamp(static_cast<int>((box.ymax() - y0) / cell) + 1, 1, 4096);
    cells.resize(static_cast<std::size_t>(nx) * ny);
    for (std::size_t i = 0; i < points.size(); ++i)
      visit(points[i], points[(i + 1) % points.size()],
            [&](std::size_t c) { cells[c].push_back(static_cast<std::uint32_t>(i)); });
  }
  static double perimeter_of(const std::vector<Vec2>& pts) {
    double l = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) l += norm(pts[(i + 1) % pts.size()] - pts[i]);
    return l;
  }
  /// Calls f(cell index) for every cell the bounding box of segment ab touches.
  template <class F>
  void visit(Vec2 a, Vec2 b, F&& f) const {
    const int i0 = std::clamp(static_cast<int>((std::min(a.x, b.x) - x0) / cell), 0, nx - 1);
    const int i1 = std::clamp(static_cast<int>((std::max(a.x, b.x) - x0) / cell), 0, nx - 1);
    const int j0 = std::clamp(static_cast<int>((std::min(a.y, b.y) - y0) / cell), 0, ny - 1);
    const int j1 = std::clamp(static_cast<int>((std::max(a.y, b.y) - y0) / cell), 0, ny - 1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) f(static_cast<std::size_t>(j) * nx + i);
  }
};

// Area and perimeter of the intersection of two simple CCW polygons A and B, with every
// decision taken by exact predicates (Epick's filtered orientation and point-in-polygon tests)
// and only the crossing points constructed in floating point: the boundary of A inside B plus
// the boundary of B inside A. Returns nullopt on any degenerate contact (a vertex on the other
// boundary, collinear overlapping edges), for which the caller falls back to the Epeck boolean.
std::optional<Overlap> overlap_by_predicates(const std::vector<Vec2>& a, const EdgeGrid& grid) {
  const std::vector<Vec2>& b = grid.points;
  auto point = [](Vec2 p) { return Epick::Point_2(p.x, p.y); };
  struct Crossing {
    double t;  // along the edge it is listed with
    Vec2 at;
  };
  std::vector<std::vector<Crossing>> on_a(a.size()), on_b(b.size());
  std::vector<std::uint32_t> seen(b.size(), UINT32_MAX);
  bool degenerate = false;
  for (std::size_t i = 0; i < a.size() && !degenerate; ++i) {
    const Vec2 a0 = a[i], a1 = a[(i + 1) % a.size()];
    const CGAL::Bbox_2 box_a(std::min(a0.x, a1.x), std::min(a0.y, a1.y), std::max(a0.x, a1.x), std::max(a0.y, a1.y));
    grid.visit(a0, a1, [&](std::size_t c) {
      for (std::uint32_t j : grid.cells[c]) {
        if (seen[j] == i || degenerate) continue;
        seen[j] = static_cast<std::uint32_t>(i);
        const Vec2 b0 = b[j], b1 = b[(j + 1) % b.size()];
        const CGAL::Bbox_2 box_b(std::min(b0.x, b1.x), std::min(b0.y, b1.y), std::max(b0.x, b1.x), std::max(b0.y, b1.y));
        if (!CGAL::do_overlap(box_a, box_b)) continue;
        const auto o1 = CGAL::orientation(point(a0), point(a1), point(b0));
        const auto o2 = CGAL::orientation(point(a0), point(a1), point(b1));
        const auto o3 = CGAL::orientation(point(b0), point(b1), point(a0));
        const auto o4 = CGAL::orientation(point(b0), point(b1), point(a1));
        if (o1 == CGAL::COLLINEAR || o2 == CGAL::COLLINEAR || o3 == CGAL::COLLINEAR || o4 == CGAL::COLLINEAR) {
          if (CGAL::do_intersect(Epick::Segment_2(point(a0), point(a1)), Epick::Segment_2(point(b0), point(b1))))
            degenerate = true;
          continue;
        }
        if (o1 == o2 || o3 == o4) continue;
        const Vec2 da = a1 - a0, db = b1 - b0;
        const double denominator = cross(da, db);
        const double t = std::clamp(cross(b0 - a0, db) / denominator, 0.0, 1.0);
        const double u = std::clamp(cross(b0 - a0, da) / denominator, 0.0, 1.0);
        const Vec2 at = a0 + t * da;
        on_a[i].push_back({t, at});
        on_b[j].push_back({u, at});
      }
    });
  }
  if (degenerate) return std::nullopt;
  std::vector<Epick::Point_2> pa, pb;
  for (Vec2 p : a) pa.push_back(point(p));
  for (Vec2 p : b) pb.push_back(point(p));
  const auto a_in_b = CGAL::bounded_side_2(pb.begin(), pb.end(), pa[0], Epick());
  const auto b_in_a = CGAL::bounded_side_2(pa.begin(), pa.end(), pb[0], Epick());
  if (a_in_b == CGAL::ON_BOUNDARY || b_in_a == CGAL::ON_BOUNDARY) return std::nullopt;
  Overlap overlap;
  // Walks one boundary, toggling inside/outside at each crossing in order along each edge, and
  // adds the shoelace terms and lengths of the pieces inside the other polygon.
  auto walk = [&](const std::vector<Vec2>& poly, std::vector<std::vector<Crossing>>& crossings, bool inside) {
    const bool start = inside;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      auto& list = crossings[i];
      std::sort(list.begin(), list.end(), [](const Crossing& x, const Crossing& y) { return x.t < y.t; });
      Vec2 from = poly[i];
      for (const Crossing& c : list) {
        if (inside) overlap.area_mm2 += 0.5 * cross(from, c.at), overlap.perimeter_mm += norm(c.at - from);
        inside = !inside;
        from = c.at;
      }
      const Vec2 to = poly[(i + 1) % poly.size()];
      if (inside) overlap.area_mm2 += 0.5 * cross(from, to), overlap.perimeter_mm += norm(to - from);
    }
    return inside == start;
  };
  if (!walk(a, on_a, a_in_b == CGAL::ON_BOUNDED_SIDE) || !walk(b, on_b, b_in_a == CGAL::ON_BOUNDED_SIDE))
    return std::nullopt;
  if (overlap.area_mm2 < 0) return std::nullopt;
  return overlap;
}

struct Clipper::Impl {
  std::vector<ExactPolygon> fixed;
  std::vector<CGAL::Bbox_2> boxes;
  std::vector<std::optional<std::pair<double, double>>> cones;
  std::vector<EdgeGrid> grids;
  bool exact_constructions = false;
};

Clipper::Clipper(const std::vector<std::vector<Vec2>>& fixed_polygons, bool exact_constructions)
    : impl_(std::make_unique<Impl>()) {
  impl_->exact_constructions = exact_constructions;
  for (const auto& points : fixed_polygons) {
    impl_->grids.emplace_back(points);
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
  if (!impl_->exact_constructions) {
    if (auto fast = overlap_by_predicates(polygon, impl_->grids[which])) return *fast;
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

ClosestPoint::Hit ClosestPoint::closest(Vec2 query, const Hit* hint) const {
  const Epick::Point_3 q(query.x, query.y, 0);
  const auto [point, primitive] =
      hint ? impl_->tree.closest_point_and_primitive(
                 q, {Epick::Point_3(hint->point.x, hint->point.y, 0),
                     impl_->segments.cbegin() + static_cast<std::ptrdiff_t>(hint->segment)})
           : impl_->tree.closest_point_and_primitive(q);
  const std::size_t segment = static_cast<std::size_t>(primitive - impl_->segments.cbegin());
  const auto& s = impl_->segments[segment];
  const Vec2 a{s.source().x(), s.source().y()}, b{s.target().x(), s.target().y()};
  const Vec2 c{point.x(), point.y()};
  const double length2 = norm2(b - a);
  const double t = length2 > 0 ? std::clamp(dot(c - a, b - a) / length2, 0.0, 1.0) : 0.0;
  return {c, segment, t, norm(query - c)};
}

}  // namespace gerosim::geometry::exact
