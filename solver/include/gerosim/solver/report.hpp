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
/// ripple_frequency_hz, shaft_frequency_hz, min_chamber_pressure_bar, cavitation_fraction,
/// mass_balance_error, revolutions, cycles, steps_per_revolution, rhs_per_revolution,
/// wall_time_s, spectrum (first harmonics), hydraulic_torque_Nm (null: the table has no force
/// columns yet).
std::string result_json(const Result& result, const GeometryModel& geometry, int indent = 2);

/// Last cycle: time_s, shaft_angle_deg, p_dc0_bar ... (gauge), V_dc0_mm3 ..., port pressures,
/// delivery_flow_lpm, suction_flow_lpm.
void write_time_series_csv(const std::filesystem::path& path, const Result& result);

/// ripple.svg (delivery pressure and flow over the last cycle, spectrum) and pv_loop.svg
/// (each chamber's pressure against its volume, the paper's figure 11).
void write_result_plots(const std::filesystem::path& folder, const Result& result, const FluidProperties& fluid);

/// Sweep outputs: a CSV row and a JSON object per point, and the P-Q curves per speed (paper
/// figure 9) with the volumetric efficiency.
void write_sweep_outputs(const std::filesystem::path& folder, const std::vector<Result>& results,
                         const GeometryModel& geometry);

}  // namespace gerosim::solver
