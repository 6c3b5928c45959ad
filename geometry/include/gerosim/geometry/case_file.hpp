#pragma once
// Case files (TOML, docs/case-file.md): which CAD files make the pump, in what units and
// placement, and the angle grid. Every error names file:line:column.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "gerosim/core/overrides.hpp"
#include "gerosim/geometry/generator.hpp"
#include "gerosim/geometry/port_plate.hpp"
#include "gerosim/geometry/pump.hpp"

namespace gerosim::geometry {

struct Case {
  std::filesystem::path path;
  std::string name, description;
  PumpDesign design;
  int angle_steps = 1440;                     ///< over one outer-rotor revolution
  /// [positions]: grid of outer-rotor centre displacements for micro-motion tables (mm; empty:
  /// a fixed-position table).
  std::vector<double> outer_dx_mm, outer_dy_mm;
  std::vector<std::filesystem::path> cad_files;  ///< sources, for provenance hashes
  std::optional<GerotorParameters> generator;  ///< set when the rotors come from parameters
  /// Set when the kidneys were designed from the rotors ([ports.designed] or timing keys in
  /// [generator]): what the designer made and why.
  std::optional<PortPlate> port_plate;
  /// What `axis = "auto"` / `rotation_deg = "auto"` found, one line per profile, in case-file
  /// syntax so that the user can pin it.
  std::vector<std::string> found_placements;
  /// What loading changed or assumed that the user should hear (loops an offset dropped, the
  /// units a DXF file declares against the case's), one line each.
  std::vector<std::string> warnings;
  std::string case_json;                       ///< the case as read, JSON text, for provenance
};

/// Reads, validates and loads the profiles. Relative CAD paths are relative to the case file.
Case load_case(const std::filesystem::path& path);
/// The same with `overrides` merged over the file (they win): gerosim-geom's --set, Python's
/// overrides=.
Case load_case(const std::filesystem::path& path, const TomlOverrides& overrides);

/// The case file of `c` with its kidneys designed from the rotors at `timing` ([ports.designed],
/// or the timing keys in [generator]), its CAD paths relative to `folder`, where it will be written.
std::string case_with_designed_ports(const Case& c, const PortTiming& timing, const std::filesystem::path& folder);

}  // namespace gerosim::geometry
