#pragma once
// Format readers behind read_cad_loops() (cad/read_cad_loops.cpp), one per file in cad/.
#include <filesystem>
#include <optional>
#include <vector>

#include "gerosim/geometry/profile.hpp"

namespace gerosim::geometry {
/// A point list: one "x y", "x, y" or "x y z" per line (z ignored), "#" comments, decimal points.
std::vector<Profile> read_txt(const std::filesystem::path& path);
/// STL sectioned at z = slice_z (default mid-height). A closed 2-manifold is walked directly
/// (slice_closed_mesh); anything else, or `general_slicer`, goes through CGAL's repair and slicer.
std::vector<Profile> read_stl_slice(const std::filesystem::path& path, std::optional<double> slice_z,
                                    bool general_slicer = false);
/// STEP through OpenCASCADE (only when built with GEROSIM_WITH_STEP): the solids sectioned at
/// z = slice_z (default mid-height), edges tessellated at `resolution` mm, chained into loops.
std::vector<Profile> read_step_slice(const std::filesystem::path& path, std::optional<double> slice_z,
                                     double resolution);
std::vector<Profile> read_dxf_loops(const std::filesystem::path& path, double arc_resolution);
/// Joins segments whose end points coincide within tolerance into closed loops.
std::vector<Profile> chain_segments(const std::vector<std::pair<Vec2, Vec2>>& segments,
                                    double tolerance, const std::string& source);
}  // namespace gerosim::geometry
