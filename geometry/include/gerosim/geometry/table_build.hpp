#pragma once
// Builds the geometry table (gerosim::table) of a pump over one outer-rotor revolution.
#include <functional>
#include <string>

#include "gerosim/geometry/case_file.hpp"
#include "gerosim/geometry/pump.hpp"
#include "gerosim/table/table.hpp"

namespace gerosim::geometry {

struct BuildOptions {
  int angle_steps = 1440;  ///< grid points over 360 z_o / z_i shaft degrees (end excluded)
  int threads = 0;         ///< 0: all hardware threads
  /// Called from the calling thread about every 1% with (angles done, total).
  std::function<void(int, int)> progress;
};

/// Table columns (name, unit) in the order written; docs/table-format.md explains each.
/// Per (angle, DC): volume mm3, dvolume_dangle mm3/deg (4th-order central differences on the
/// volume itself, so that its integral matches the volume change), port areas, perimeters and
/// hydraulic diameters, gap height/length, seal radii, wall speeds, contact rotation.
table::Table build_table(const Pump& pump, const BuildOptions& options);

/// Adds provenance (tool version, git commit, UTC date, SHA-256 of the CAD files, the case) to
/// a table built from a case.
void add_provenance(table::Table& table, const Case& c, const std::string& tool);

}  // namespace gerosim::geometry
