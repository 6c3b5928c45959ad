#pragma once
// A generated pump written as a user's own would be: rotor outlines (TXT, STL, DXF), kidneys
// designed from the rotors, a case file and an operating file, ready to build and run.
#include <filesystem>
#include <string>
#include <vector>

#include "gerosim/geometry/case_file.hpp"
#include "gerosim/geometry/generator.hpp"
#include "gerosim/geometry/port_plate.hpp"

namespace gerosim::geometry {

struct GeneratedPumpOptions {
  std::string name = "gerotor";      ///< file-name prefix (plain, no folders)
  double port_resolution_mm = 0.2;   ///< kidney point spacing
  double outer_diameter_mm = 0;      ///< outer rotor's outside (rim, journal); 0: 3 x the root radius, at least 2 x root + 6 mm
  double bore_diameter_mm = -1;      ///< inner rotor's shaft bore; < 0: 60 % of the valley circle; 0: none
  PortTiming timing;                 ///< the port plate designer's timing
};

struct GeneratedPump {
  std::vector<std::filesystem::path> files;  ///< everything written, in order
  std::filesystem::path case_file, operating_file;
  double outer_diameter_mm = 0, bore_diameter_mm = 0;
  PortPlate plate;
};

/// The outer and bore diameters `options` ask for or default to, checked against the rotors
/// (InputError naming the option and the limit).
void resolve_diameters(const GerotorParameters& p, const GerotorProfiles& rotors, GeneratedPumpOptions& options);

/// Writes NAME_{inner,outer}.{txt,stl,dxf}, NAME_{suction,delivery}.txt (kidneys designed from
/// the rotors), NAME.toml (the case on those files, with its faces) and NAME_operating.toml (oil,
/// 10 bar at 1000 rpm, films of 20 um, the journal bearing from the outer diameter and width, the
/// slot and map from the rotor size) into `folder`.
GeneratedPump write_generated_pump(const GerotorParameters& p, GeneratedPumpOptions options, const std::filesystem::path& folder);

/// What an operating file for a first run needs to know of the pump.
struct OperatingSizes {
  std::string name, table_file;
  double outer_diameter_mm = 0, width_mm = 0;  ///< the journal bearing: the outer rotor's outside
  double slot_width_mm = 0, slot_length_mm = 0;  ///< the paper's slot (lateral = "slot")
  std::string written_by;
  std::vector<std::string> notes;  ///< what had to be assumed (no outside diameter in the case)
};
/// The sizes of a case's pump (gerosim-geom init): the bearing from its faces' rim or its CAD
/// file's outside loop (else 1.25 x the working outline, with a note), the slot round the
/// chambers' mean radius.
OperatingSizes operating_sizes(const Case& c, const std::string& table_file);
/// An operating file for a first run (docs/operating-file.md): oil at 50 degC, 10 bar at
/// 1000 rpm, films of 20 um, the journal bearing, slot, map and sweep from the sizes.
std::string operating_text(const OperatingSizes& sizes);

}  // namespace gerosim::geometry
