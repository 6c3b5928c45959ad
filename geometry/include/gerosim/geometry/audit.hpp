#pragma once
// The geometry audit: what a designer checks before any fluid simulation. Computed from the
// table alone (so it also audits tables built elsewhere), plus pictures from the pump.
#include <filesystem>
#include <string>
#include <vector>

#include "gerosim/geometry/pump.hpp"
#include "gerosim/table/table.hpp"

namespace gerosim::geometry {

struct ChamberAudit {
  int dc = 0;
  double volume_min_mm3 = 0, volume_max_mm3 = 0;
  double angle_at_min_deg = 0, angle_at_max_deg = 0;
};

/// An angle range in which a DC is open to both ports at once (a short circuit from delivery
/// to suction) or connected to neither while its volume changes (trapped: compression or
/// cavitation).
struct TimingFault {
  int dc = 0;
  std::string kind;          ///< "open_to_both_ports" or "trapped"
  double from_deg = 0, to_deg = 0;
  double worst = 0;          ///< both: min of the two areas (mm2); trapped: |volume change| (mm3)
};

/// A design-rule finding of the audit (docs/cli-gerosim-geom.md lists the rules).
struct Finding {
  std::string severity;  ///< "error": the pump cannot work (build refuses it); "warning": it works badly
  std::string rule;      ///< e.g. "port_never_opens", "ports_cross_connect", "volume_jump"
  std::string message;   ///< what, where (DC, angles) and what to change
};

struct Audit {
  std::vector<ChamberAudit> chambers;
  /// Theoretical displacement per shaft revolution: sum over DCs of (V_max - V_min) * z_i / z_o
  /// (= z_i (V_max - V_min) when the chambers are alike).
  double displacement_cm3_per_rev = 0;
  /// (q_max - q_min) / q_mean of the kinematic flow q = sum over DCs of max(0, -dV/dangle).
  double kinematic_flow_irregularity = 0;
  double port_area_max_mm2[2] = {0, 0};  ///< [suction, delivery], over DCs and angles
  double gap_height_min_mm = 0, gap_height_max_mm = 0;
  /// max |V(j+1) - V(j) - trapezoid of dV/dangle| over angles and DCs, relative to the volume
  /// swing: small when the volume curve is continuous and its derivative consistent with it.
  double volume_continuity_residual = 0;
  /// max - min over angles of the sum of all DC volumes (the chambers partition the free
  /// space, so this must be round-off for rigid rotors).
  double volume_sum_variation_mm3 = 0;
  std::vector<TimingFault> faults;
  /// The drive rotor's contact rotation at each table angle (deg; empty when the table has no
  /// contact_rotation column, all zero without contact_rotation).
  std::vector<double> angle_deg, contact_rotation_deg;
  std::vector<Finding> findings;
  bool has_errors() const;
  bool has_warnings() const;
};

Audit audit_table(const table::Table& table);

/// The pressures the timing analysis assumes (gauge; docs/port-plate.md).
struct TimingConditions {
  double suction_pressure_bar = 0;
  double delivery_pressure_bar = 10;
  double bulk_modulus_bar = 15000;  ///< mineral oil, about 1.5 GPa
};

/// One stretch of a DC's port connection: "suction", "delivery", "both" (cross-connected) or
/// "trapped". A trapped stretch carries the pressure of a leak-free chamber that starts at the
/// pressure of the port it was last open to and follows p = p0 + K ln(V0 / V): at the stretch's
/// end (what meets the next port) and its extremes.
struct ConnectionInterval {
  int dc = 0;
  std::string state;
  double from_deg = 0, to_deg = 0;  ///< shaft angles of the first and last table angle in it
  double volume_from_mm3 = 0, volume_to_mm3 = 0;
  double start_pressure_bar = 0, end_pressure_bar = 0, peak_pressure_bar = 0, lowest_pressure_bar = 0;
};

/// Every DC's connection stretches over one period, in angle order from the table's first angle
/// (a stretch that wraps round the period is joined into one, starting before the first angle).
std::vector<ConnectionInterval> connection_intervals(const table::Table& table, const TimingConditions& conditions);
/// The intervals as a JSON array text and as terminal lines (DC `dc` only).
std::string connection_intervals_json(const std::vector<ConnectionInterval>& intervals, const TimingConditions& conditions);
std::string connection_intervals_text(const std::vector<ConnectionInterval>& intervals, int dc = 0);
/// Timing chart as in pump catalogues: DC `dc`'s volume over one period with its connection
/// stretches as bands, the dead centres marked, and the trapped stretches' pressure estimate
/// below it; headed by `name` (or the table's case name).
void write_timing_chart(const std::filesystem::path& path, const table::Table& table, const TimingConditions& conditions,
                        int dc = 0, const std::string& name = "");

/// Audit as JSON text (keys carry units), optionally with the pump's profile checks and seals.
/// `found_placements`: what "auto" axes and rotations of the case found (Case::found_placements).
std::string audit_json(const Audit& audit, const Pump* pump, const std::vector<std::string>& found_placements = {});
/// Human-readable summary for the terminal.
std::string audit_text(const Audit& audit, const std::vector<std::string>& found_placements = {});

/// SVG of the features vs angle of one DC (the paper's figure 6) and the volumes of all DCs.
void write_feature_plots(const std::filesystem::path& path, const table::Table& table, int dc = 0);
/// SVG of rotors, ports, chambers and seals at `count` angles over one tooth pitch.
void write_rotor_pictures(const std::filesystem::path& path, const Pump& pump, const std::string& name, int count = 4);
/// ParaView input (audit/vtk.cpp): legacy-VTK polydata of the chambers (cell data dc,
/// volume_mm3) and of both rotors at `frames` angles over one outer-rotor revolution, each region
/// as triangles plus its outline as polylines, indexed by chambers.vtk.series and
/// rotors.vtk.series (their "time" is the shaft angle in degrees: the geometry has no speed),
/// and the port plate in ports.vtk.
void write_vtk_series(const std::filesystem::path& folder, const Pump& pump, int frames);

/// A solve's time series (time_series.csv), the per-chamber columns NAME_dcK[_UNIT] gathered
/// into fields NAME[_UNIT] over the chambers.
struct SolutionSeries {
  struct Sample {
    double time_s = 0, shaft_angle_deg = 0;
    std::vector<std::vector<double>> values;  ///< per field, per chamber
  };
  std::vector<std::string> fields;
  int chambers = 0;
  std::vector<Sample> samples;
};
/// Reads a time_series.csv; InputError naming the file, line and column otherwise.
SolutionSeries read_solution_series(const std::filesystem::path& csv);
/// The same files as write_vtk_series at `frames` of the solve's samples (evenly spread), the
/// series' time in seconds from the first sample, every solved field as chamber cell data.
void write_vtk_solution(const std::filesystem::path& folder, const Pump& pump, const SolutionSeries& series, int frames);

}  // namespace gerosim::geometry
