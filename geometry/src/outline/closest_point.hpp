#pragma once
// Closest-point queries on a closed polyline: the rotors' signed distances behind every seal,
// contact rotation and gap feature (pump.cpp), tens of thousands per table.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gerosim/geometry/vec2.hpp"

namespace gerosim::geometry {

/// Closest point of a closed polyline to a query point, by a bounding-box tree over runs of
/// consecutive segments: a polyline's neighbours in order are neighbours in space, so halving
/// the index range gives tight boxes with no sorting. Branch and bound visits the nearer box
/// first and skips any box farther than the best so far (a nearby hint's segment starts it).
/// Replaces a CGAL AABB tree whose generic 3-D traversal took 44 % of a snapshot; the answer is
/// the same point, and ties between segments go to the lower index, so it does not depend on
/// the visiting order or the hint.
/// With a hint, the segments within `chain_reach` of its segment answer alone when they are
/// provably nearer than all others: every other segment lies at least clear_radius_ from the
/// hint's vertex, hence at least clear_radius_ - |q - vertex| from q (the triangle inequality).
/// Queries that walk along an outline (seals, gap films) then skip the tree.
class ClosestPoint {
public:
  explicit ClosestPoint(const std::vector<Vec2>& closed_polyline);

  struct Hit {
    Vec2 point;            ///< closest point on the polyline
    std::size_t segment;   ///< segment i runs from vertex i to vertex i+1 (mod n)
    double t;              ///< position along that segment, [0, 1]
    double distance;       ///< >= 0
  };
  /// `hint`, a hit of a nearby earlier query, gives a first bound on the distance (the result
  /// does not depend on it).
  Hit closest(Vec2 query, const Hit* hint = nullptr) const;

private:
  struct Node {
    Vec2 lo, hi;                 // bounding box of segments [first, first + count)
    std::uint32_t first, count;  // a leaf if count <= leaf_size
    std::uint32_t left, right;   // children (nodes_ indices), if not a leaf
  };
  static constexpr std::uint32_t leaf_size = 4;
  static constexpr std::size_t chain_reach = 8;
  std::uint32_t build(std::uint32_t first, std::uint32_t count);
  // Segment i against the best so far; ties go to the lower index.
  void consider(Vec2 q, std::size_t i, double& best2, std::size_t& best, double& best_t) const {
    const double t = std::clamp(dot(q - start_[i], direction_[i]) * inverse_length2_[i], 0.0, 1.0);
    const double d2 = norm2(q - (start_[i] + t * direction_[i]));
    if (d2 < best2 || (d2 == best2 && i < best)) best2 = d2, best = i, best_t = t;
  }
  /// Branch and bound from the root, from the bound (best2, best, best_t); segments for which
  /// skip(i) holds are left out.
  template <class Skip>
  void search(Vec2 q, double& best2, std::size_t& best, double& best_t, Skip&& skip) const;

  std::vector<Vec2> start_, direction_;  // segment i = start_[i] + t direction_[i], t in [0, 1]
  std::vector<double> inverse_length2_;  // 0 for a zero-length segment
  std::vector<Node> nodes_;              // nodes_[0] is the root
  // Per vertex i: the distance to the nearest segment outside i - chain_reach .. i + chain_reach
  // (infinite when that chain is the whole outline).
  std::vector<double> clear_radius_;
  double rounding_margin_ = 0;           // far above the rounding of any distance here
};

}  // namespace gerosim::geometry
