#pragma once
// Operating files (TOML, docs/operating-file.md): fluid, boundary conditions, leakage, solver
// options and sweep ranges. Pressures at this interface are gauge (relative to 1 bar) unless a
// key says _abs. Every error names file:line:column.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "gerosim/solver/pump_model.hpp"

namespace gerosim::solver {

struct Sweep {
  std::vector<double> speeds_rpm;
  std::vector<double> delivery_pressures_bar;  ///< gauge; or
  std::vector<double> load_orifices_mm2;
};

struct SolverCase {
  std::filesystem::path path;
  std::string name;
  std::optional<std::filesystem::path> table;  ///< relative to the file
  ModelParameters model;
  OperatingPoint point;  ///< the default operating point
  SolveOptions options;
  Sweep sweep;
  Sweep map;  ///< [map]: the efficiency map's speeds and delivery pressures (gerosim-solve map)
  /// The [line] as given, also when `enabled = false` (command-line flags can switch it on).
  std::optional<LineParameters> line;
};

SolverCase load_solver_case(const std::filesystem::path& path);

}  // namespace gerosim::solver
