#pragma once
// The CGAL-backed kernels, all in exact.cpp so that CGAL's slow headers compile once.
// Exact predicates throughout; booleans use the exact-constructions kernel (Epeck).
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "gerosim/geometry/vec2.hpp"

namespace gerosim::geometry::exact {

/// CGAL::is_simple_2 with exact predicates.
bool is_simple(const std::vector<Vec2>& polygon);
/// The same answer by a tree of boxes over runs of consecutive edges: only edges whose boxes
/// meet are tested (exact predicates). 8x faster than the sweep on a chamber, whose two walls
/// come close only at the seals, but quadratic where many boxes overlap: for the pump's own
/// polygons, not for outlines from files.
bool is_simple_by_box_tree(const std::vector<Vec2>& polygon);

/// Area and boundary length of the intersection of a polygon with a fixed one.
struct Overlap {
  double area_mm2 = 0;
  double perimeter_mm = 0;
};

/// Intersection against a fixed set of polygons (the ports). By default every decision (which
/// edges cross, which pieces lie inside) is taken with exact predicates and only the crossing
/// points are constructed in floating point; any degenerate contact (a vertex on the other
/// boundary, overlapping collinear edges) falls back to CGAL's exact-constructions (Epeck)
/// boolean. With exact_constructions every intersection is an Epeck boolean. Both agree to
/// round-off (tested). One instance per thread: CGAL's lazy exact numbers are not safe to share.
class Clipper {
public:
  explicit Clipper(const std::vector<std::vector<Vec2>>& fixed_polygons, bool exact_constructions = false);
  ~Clipper();
  Clipper(Clipper&&) noexcept;
  /// Intersection of `polygon` (simple, CCW) with each fixed polygon, in their order.
  std::vector<Overlap> intersect(const std::vector<Vec2>& polygon) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Triangles that cover a polygon with holes exactly (outline/triangulate.cpp): the loops'
/// vertices (and any point where two edges cross) and counter-clockwise index triples.
/// Degenerate loops (repeated points, edges that touch) are allowed.
struct Triangulation {
  std::vector<Vec2> points;
  std::vector<std::array<int, 3>> triangles;
};
Triangulation triangulate(const std::vector<Vec2>& outline, const std::vector<std::vector<Vec2>>& holes = {});

}  // namespace gerosim::geometry::exact
