#pragma once
// Closest-point queries on a closed polyline: the rotors' signed distances behind every seal,
// contact rotation and gap feature (pump.cpp), tens of thousands per table.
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
  std::uint32_t build(std::uint32_t first, std::uint32_t count);

  std::vector<Vec2> start_, direction_;  // segment i = start_[i] + t direction_[i], t in [0, 1]
  std::vector<double> inverse_length2_;  // 0 for a zero-length segment
  std::vector<Node> nodes_;              // nodes_[0] is the root
};

}  // namespace gerosim::geometry
