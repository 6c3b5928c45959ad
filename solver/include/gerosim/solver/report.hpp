#pragma once
// Outputs of the solver: JSON summaries (keys carry units), CSV time series, SVG plots.
// Every file is written atomically.
#include <filesystem>
#include <string>
#include <vector>

#include "gerosim/solver/pump_model.hpp"

namespace gerosim::solver {

/// One operating point's summary. Keys: speed_rpm, delivery_pressure_bar (gauge, mean),
/// delivery_flow_lpm, suction_flow_lpm, theoretical_flow_lpm, leakage_flow_lpm,
/// lateral_leakage_lpm, volumetric_efficiency, ripple_pp_bar, flow_ripple_pp_lpm,
/// ripple_frequency_hz, shaft_frequency_hz, min_chamber_pressure_bar, max_gas_fraction, cavitating_share, shaft_torque_Nm, friction_torque_Nm, efficiencies,
/// mass_balance_error, revolutions, cycles, steps_per_revolution, rhs_per_revolution,
/// wall_time_s, spectrum (first harmonics), mean_tip_gap_um; loads (null without force
/// columns in the table): hydraulic_torque_Nm (mean shaft torque), hydraulic_torque_pp_Nm,
/// shaft_bearing_load_mean_N / _max_N, outer_rotor_load_mean_N / _max_N; "bearing" (min film,
/// eccentricity, friction torque, orbit) and "line" (sensor pressure and ripple) when modelled.
/// With `fixed_nominal` and `fixed_settled` (a micro-motion run's baselines, MicroMotionRun):
/// "fixed_nominal_position" and "fixed_settled_position", each with its flow, efficiency and
/// the change of volumetric efficiency that the motion brings against it.
std::string result_json(const Result& result, const GeometryModel& geometry, int indent = 2,
                        const Result* fixed_nominal = nullptr, const Result* fixed_settled = nullptr);

/// Last cycle: time_s, shaft_angle_deg, per chamber p_dcK_bar (gauge), V_dcK_mm3,
/// gas_fraction_dcK, q_from_suction_dcK_lpm and q_from_delivery_dcK_lpm, then the ports, flows,
/// loads, bearing and line columns (docs/cli-gerosim-solve.md lists them all).
void write_time_series_csv(const std::filesystem::path& path, const Result& result);
/// The same columns as values (NaN where the CSV has an empty cell), for other front ends.
struct TimeSeriesColumn {
  std::string name;
  std::vector<double> values;
};
std::vector<TimeSeriesColumn> time_series_columns(const Result& result);

/// ripple.svg (delivery pressure and flow over the last cycle, spectrum; the sensor pressure
/// with a line, in ripple_sensor.svg), pv_loop.svg (each chamber's pressure against its volume, the paper's figure
/// 11), loads.svg (forces on both rotors and the shaft torque vs angle) and, with a bearing,
/// orbit.svg (the outer-rotor centre in its clearance circle, the film thickness vs angle).
/// Angle axes run from 0 over one period (the table's angles, so that they line up with the
/// port-timing chart) with DC 0's port openings shaded; with micro-motion, `fixed` (the same
/// point with the rotor held) is drawn beside the orbit.
struct PlotOptions {
  bool all_chambers = false;  ///< p-V and p-angle of every DC (default: DC 0, the others differ in phase only)
};
void write_result_plots(const std::filesystem::path& folder, const Result& result, const GeometryModel& geometry,
                        const FluidProperties& fluid, const Result* fixed = nullptr, const PlotOptions& options = {});

/// Sweep outputs: a CSV row and a JSON object per point, and the P-Q curves per speed (paper
/// figure 9) with the volumetric efficiency.
void write_sweep_outputs(const std::filesystem::path& folder, const std::vector<Result>& results,
                         const GeometryModel& geometry);

/// The ripple at the line's sensor for several speeds (the paper's figure 10): ripple_sensor.svg
/// (sensor pressure minus its mean vs shaft angle, one curve per speed), ripple_sensor.csv, .json.
void write_sensor_ripple(const std::filesystem::path& folder, const std::vector<Result>& results, const std::string& pump_name = "pump");

}  // namespace gerosim::solver
