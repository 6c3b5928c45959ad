#include "outline/exact.hpp"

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

namespace {

// Sign of the turn a -> b -> c, exact (CGAL's filtered predicate).
int orientation(Vec2 a, Vec2 b, Vec2 c) {
  return static_cast<int>(CGAL::orientation(Epick::Point_2(a.x, a.y), Epick::Point_2(b.x, b.y), Epick::Point_2(c.x, c.y)));
}
// For c collinear with a and b: does c lie on the closed segment ab? Coordinate comparisons only.
bool within(Vec2 a, Vec2 b, Vec2 c) {
  return std::min(a.x, b.x) <= c.x && c.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= c.y && c.y <= std::max(a.y, b.y);
}
bool closed_segments_meet(Vec2 p1, Vec2 p2, Vec2 q1, Vec2 q2) {
  const int o1 = orientation(p1, p2, q1), o2 = orientation(p1, p2, q2), o3 = orientation(q1, q2, p1), o4 = orientation(q1, q2, p2);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && within(p1, p2, q1)) || (o2 == 0 && within(p1, p2, q2)) || (o3 == 0 && within(q1, q2, p1)) ||
         (o4 == 0 && within(q1, q2, p2));
}
// Edges (v, a) and (v, b) of a polygon meeting at v overlap if a and b lie on the same ray from v.
bool folds_back(Vec2 v, Vec2 a, Vec2 b) {
  if (orientation(a, v, b) != 0) return false;
  auto side = [](double from, double to) { return (to > from) - (to < from); };
  return side(v.x, a.x) == side(v.x, b.x) && side(v.y, a.y) == side(v.y, b.y);
}

// Boxes over runs of consecutive edges (edge i from vertex i to i + 1), halved down to 4. A run
// whose edges all head into one quadrant (dx of one sign or 0, dy too) is monotone in x and y and
// cannot cross itself: such runs, and neighbouring runs that are monotone together, need no
// tests. Chamber walls are a few long monotone arcs.
struct Direction {
  bool monotone = true;
  int sx = 0, sy = 0;  // the common signs (0: none yet)
};

Direction combine(Direction a, Direction b) {
  Direction c;
  c.monotone = a.monotone && b.monotone && (a.sx == 0 || b.sx == 0 || a.sx == b.sx) && (a.sy == 0 || b.sy == 0 || a.sy == b.sy);
  c.sx = a.sx ? a.sx : b.sx, c.sy = a.sy ? a.sy : b.sy;
  return c;
}

struct BoxNode {
  Vec2 lo, hi;
  std::uint32_t first, count, left, right;
  Direction direction;
  bool leaf() const { return count <= 4; }
};

bool boxes_meet(Vec2 alo, Vec2 ahi, Vec2 blo, Vec2 bhi) { return alo.x <= bhi.x && blo.x <= ahi.x && alo.y <= bhi.y && blo.y <= ahi.y; }

// The tree over a polygon's edges, into `nodes` (the root first).
std::uint32_t build_box_tree(const std::vector<Vec2>& polygon, std::uint32_t first, std::uint32_t count, std::vector<BoxNode>& nodes) {
  const std::size_t n = polygon.size();
  const auto index = static_cast<std::uint32_t>(nodes.size());
  nodes.push_back({polygon[first], polygon[first], first, count, 0, 0, {}});
  if (count <= 4) {
    Vec2 lo = polygon[first], hi = lo;
    Direction d;
    for (std::uint32_t i = first; i < first + count; ++i) {
      const Vec2 a = polygon[i], b = polygon[(i + 1) % n];
      d = combine(d, {true, (b.x > a.x) - (b.x < a.x), (b.y > a.y) - (b.y < a.y)});
      lo = {std::min(lo.x, b.x), std::min(lo.y, b.y)}, hi = {std::max(hi.x, b.x), std::max(hi.y, b.y)};
    }
    nodes[index].lo = lo, nodes[index].hi = hi, nodes[index].direction = d;
    return index;
  }
  const std::uint32_t left = build_box_tree(polygon, first, count / 2, nodes);
  const std::uint32_t right = build_box_tree(polygon, first + count / 2, count - count / 2, nodes);
  BoxNode& node = nodes[index];
  node.left = left, node.right = right;
  node.lo = {std::min(nodes[left].lo.x, nodes[right].lo.x), std::min(nodes[left].lo.y, nodes[right].lo.y)};
  node.hi = {std::max(nodes[left].hi.x, nodes[right].hi.x), std::max(nodes[left].hi.y, nodes[right].hi.y)};
  node.direction = combine(nodes[left].direction, nodes[right].direction);
  return index;
}

// Edges (v, a) and (v, b) meeting at v overlap only if they head the same way from v: not when
// the angle between them is over 60 degrees (in floating point, far from any doubt).
bool adjacent_fold(Vec2 v, Vec2 a, Vec2 b) {
  const Vec2 u = a - v, w = b - v;
  if (dot(u, w) <= 0.5 * std::sqrt(norm2(u) * norm2(w))) return false;
  return folds_back(v, a, b);
}

// Edges i < j of the polygon: neighbours may only share their common vertex, others nothing.
bool edges_clash(const std::vector<Vec2>& polygon, std::size_t i, std::size_t j) {
  const std::size_t n = polygon.size();
  const Vec2 a = polygon[i], b = polygon[(i + 1) % n], c = polygon[j], d = polygon[(j + 1) % n];
  if (!boxes_meet({std::min(a.x, b.x), std::min(a.y, b.y)}, {std::max(a.x, b.x), std::max(a.y, b.y)},
                  {std::min(c.x, d.x), std::min(c.y, d.y)}, {std::max(c.x, d.x), std::max(c.y, d.y)}))
    return false;
  if (j == i + 1) return adjacent_fold(b, a, d);
  if (i == 0 && j == n - 1) return adjacent_fold(a, b, c);
  return closed_segments_meet(a, b, c, d);
}

}  // namespace

bool is_simple_by_box_tree(const std::vector<Vec2>& polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (polygon[i] == polygon[(i + 1) % n]) return false;  // a repeated vertex, as CGAL::is_simple_2 sees it
  thread_local std::vector<BoxNode> nodes;  // per thread, reused: every chamber at every angle
  nodes.clear();
  build_box_tree(polygon, 0, static_cast<std::uint32_t>(n), nodes);
  // Every pair of edges whose boxes meet, from the pairs of tree nodes whose boxes meet; x
  // precedes y in the polygon's order.
  thread_local std::vector<std::pair<std::uint32_t, std::uint32_t>> pending;
  pending.assign(1, {0, 0});
  while (!pending.empty()) {
    const auto [x, y] = pending.back();
    pending.pop_back();
    const BoxNode& a = nodes[x];
    const BoxNode& b = nodes[y];
    if (x == y ? a.direction.monotone
               : !boxes_meet(a.lo, a.hi, b.lo, b.hi) || (a.first + a.count == b.first && combine(a.direction, b.direction).monotone))
      continue;
    if (a.leaf() && b.leaf()) {
      for (std::uint32_t i = a.first; i < a.first + a.count; ++i)
        for (std::uint32_t j = x == y ? i + 1 : b.first; j < b.first + b.count; ++j)
          if (edges_clash(polygon, i, j)) return false;
      continue;
    }
    if (x == y) {
      pending.push_back({a.left, a.left}), pending.push_back({a.right, a.right}), pending.push_back({a.left, a.right});
    } else if (b.leaf() || (!a.leaf() && a.count >= b.count)) {
      pending.push_back({a.left, y}), pending.push_back({a.right, y});
    } else {
      pending.push_back({x, b.left}), pending.push_back({x, b.right});
    }
  }
  return true;
}

// Uniform grid of a fixed polygon's edges, for finding the edges near a query segment.
struct EdgeGrid {
  std::vector<Vec2> points;
  std::vector<Epick::Point_2> exact_points;  // the same, for CGAL's predicates
  CGAL::Bbox_2 box;
  double x0 = 0, y0 = 0, cell = 1;
  int nx = 1, ny = 1;
  std::vector<std::vector<std::uint32_t>> cells;

  explicit EdgeGrid(const std::vector<Vec2>& polygon) : points(polygon) {
    for (Vec2 p : points) box += CGAL::Bbox_2(p.x, p.y, p.x, p.y), exact_points.emplace_back(p.x, p.y);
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
    std::uint32_t edge;  // of the polygon it is listed with
    double t;            // along that edge
    Vec2 at;
  };
  // Per thread, reused: this runs for every chamber, port and angle of a table.
  thread_local std::vector<Crossing> on_a, on_b;
  thread_local std::vector<std::uint32_t> seen;  // the last edge of a that tested each edge of b
  thread_local std::vector<Epick::Point_2> pa;
  on_a.clear(), on_b.clear();
  seen.assign(b.size(), UINT32_MAX);
  bool degenerate = false;
  for (std::size_t i = 0; i < a.size() && !degenerate; ++i) {
    const Vec2 a0 = a[i], a1 = a[(i + 1) % a.size()];
    const CGAL::Bbox_2 box_a(std::min(a0.x, a1.x), std::min(a0.y, a1.y), std::max(a0.x, a1.x), std::max(a0.y, a1.y));
    if (!CGAL::do_overlap(box_a, grid.box)) continue;  // (the grid would clamp it onto its border cells)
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
        on_a.push_back({static_cast<std::uint32_t>(i), t, at});
        on_b.push_back({j, u, at});
      }
    });
  }
  if (degenerate) return std::nullopt;
  pa.clear();
  for (Vec2 p : a) pa.push_back(point(p));
  const auto a_in_b = CGAL::bounded_side_2(grid.exact_points.begin(), grid.exact_points.end(), pa[0], Epick());
  const auto b_in_a = CGAL::bounded_side_2(pa.begin(), pa.end(), grid.exact_points[0], Epick());
  if (a_in_b == CGAL::ON_BOUNDARY || b_in_a == CGAL::ON_BOUNDARY) return std::nullopt;
  Overlap overlap;
  // Walks one boundary, toggling inside/outside at each crossing in order along each edge, and
  // adds the shoelace terms and lengths of the pieces inside the other polygon.
  auto walk = [&](const std::vector<Vec2>& poly, std::vector<Crossing>& crossings, bool inside) {
    std::sort(crossings.begin(), crossings.end(),
              [](const Crossing& x, const Crossing& y) { return x.edge != y.edge ? x.edge < y.edge : x.t < y.t; });
    const bool start = inside;
    auto next = crossings.begin();
    for (std::size_t i = 0; i < poly.size(); ++i) {
      Vec2 from = poly[i];
      for (; next != crossings.end() && next->edge == i; ++next) {
        if (inside) overlap.area_mm2 += 0.5 * cross(from, next->at), overlap.perimeter_mm += norm(next->at - from);
        inside = !inside;
        from = next->at;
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

std::vector<Overlap> Clipper::intersect(const std::vector<Vec2>& polygon) const {
  // The polygon's box and cone once for all the fixed ones (the cone takes an atan2 per vertex).
  CGAL::Bbox_2 box;
  for (Vec2 p : polygon) box += CGAL::Bbox_2(p.x, p.y, p.x, p.y);
  std::optional<std::optional<std::pair<double, double>>> cone;
  std::vector<Overlap> overlaps(impl_->fixed.size());
  for (std::size_t which = 0; which < overlaps.size(); ++which) {
    if (!CGAL::do_overlap(box, impl_->boxes[which])) continue;
    if (impl_->cones[which]) {
      if (!cone) cone = angular_range(polygon);
      if (*cone && cones_disjoint(**cone, *impl_->cones[which])) continue;
    }
    if (!impl_->exact_constructions) {
      if (auto fast = overlap_by_predicates(polygon, impl_->grids[which])) {
        overlaps[which] = *fast;
        continue;
      }
    }
    std::vector<ExactPolygonWithHoles> pieces;
    CGAL::intersection(to_exact(polygon), impl_->fixed[which], std::back_inserter(pieces));
    Overlap& overlap = overlaps[which];
    for (const auto& piece : pieces) {
      overlap.area_mm2 += CGAL::to_double(piece.outer_boundary().area());
      overlap.perimeter_mm += boundary_length(piece.outer_boundary());
      for (auto hole = piece.holes_begin(); hole != piece.holes_end(); ++hole) {
        overlap.area_mm2 += CGAL::to_double(hole->area());  // holes are clockwise: negative area
        overlap.perimeter_mm += boundary_length(*hole);
      }
    }
  }
  return overlaps;
}

}  // namespace gerosim::geometry::exact
