#pragma once
// Builds the geometry table (gerosim::table) of a pump over one outer-rotor revolution.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "gerosim/geometry/case_file.hpp"
#include "gerosim/geometry/pump.hpp"
#include "gerosim/table/table.hpp"

namespace gerosim::geometry {

/// Elimination orders of a table's face films, [film angle step * 2 + side] (FaceNetwork::
/// elimination_rank; empty where that table did not solve the film itself).
struct FilmOrders {
  std::vector<std::vector<int>> ranks;
};

struct BuildOptions {
  int angle_steps = 1440;  ///< grid points over 360 z_o / z_i shaft degrees (end excluded)
  int threads = 0;         ///< 0: all hardware threads
  /// Micro-motion tables: a grid of outer-rotor centre displacements from the design's placement
  /// (mm, strictly increasing; both empty for a fixed-position table, else both non-empty).
  /// The table then has position axes "outer_dx" and "outer_dy" (mm, dy fastest).
  std::vector<double> outer_dx_mm, outer_dy_mm;
  /// Called from the calling thread about every 1% with (snapshots done, total).
  std::function<void(int, int)> progress;
  /// Evaluate every angle even when the rotors repeat tooth by tooth (by default such a pump's
  /// table comes from the first chamber pitch's snapshots, renumbered: a z_o-th of the work).
  bool full_evaluation = false;
  /// The face films factorised in the elimination orders of a nearly equal pump's films (a
  /// stack-up's nominal design) instead of each ordered afresh: the ordering is a seventh of a
  /// stack-up sample's table. Any order is exact; the films differ by round-off.
  std::shared_ptr<const FilmOrders> film_orders;
  /// If set, receives this table's film orders.
  FilmOrders* film_orders_out = nullptr;
};

/// Table columns (name, unit) in the order written; docs/table-format.md explains each.
/// Per (angle, DC): volume mm3, dvolume_dangle mm3/deg (4th-order central differences on the
/// volume itself, so that its integral matches the volume change), port areas, perimeters and
/// hydraulic diameters, gap height/length, seal radii, wall speeds, contact rotation, pressure
/// force and torque coefficients on both rotors. With a position grid, every grid point is a
/// pump of its own (the outer rotor displaced), all built in one parallel pass; a grid point at
/// which the rotors interfere is an error naming it.
table::Table build_table(const Pump& pump, const BuildOptions& options);

/// Adds provenance (tool version, git commit, UTC date, SHA-256 of the CAD files, the case) to
/// a table built from a case.
void add_provenance(table::Table& table, const Case& c, const std::string& tool);

/// What `gerosim-geom build` does, for every front end (CLI, Python): the case's table with the
/// case's angle steps (unless `angle_steps` is given) and position grid, refused with a
/// GeometryError listing the audit's errors when the pump cannot work, the audit's warnings
/// handed to `warn`, provenance added under the name `tool`.
table::Table build_case_table(const Case& c, BuildOptions options, const std::string& tool,
                              const std::function<void(const std::string&)>& warn = {});

/// Throws InputError unless `table` (read from `table_path`) was built from this case: the same
/// tooth counts, the same case content (comments and formatting aside) and CAD files with the
/// SHA-256 they had then. Names what differs and says to rebuild.
void check_table_belongs_to(const table::Table& table, const Case& c, const std::string& table_path);

}  // namespace gerosim::geometry
