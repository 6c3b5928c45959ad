#pragma once
// The section of a clean triangle mesh by a plane z = const, without a CGAL mesh: CAD exports
// of rotors are closed 2-manifolds, and for them welding the STL's repeated vertices and
// walking from facet to facet across the cut edges gives the loops in a few milliseconds. CGAL's
// repair, orientation and slicer (an AABB tree for one plane) took a fifth of a G78 table build.
#include <array>
#include <optional>
#include <vector>

#include "gerosim/geometry/vec2.hpp"

namespace gerosim::geometry {

/// The loops where the plane z = height cuts a triangle mesh given as corners (three per
/// facet, facets with an area only), each loop as points in order (not repeating the first).
/// nullopt when the simple walk does not apply: a corner lies in the plane, or a cut edge is not
/// shared by exactly two facets (an open, non-manifold or duplicated mesh); the caller then
/// takes CGAL's general slicer, which repairs and orients such meshes first.
std::optional<std::vector<std::vector<Vec2>>> slice_closed_mesh(const std::vector<std::array<double, 3>>& corners,
                                                                double height);

}  // namespace gerosim::geometry
