#pragma once
// Efficiency maps: volumetric, hydromechanical and total efficiency and the shaft torque over a
// speed x delivery-pressure grid, the form of pump data sheets (gerosim-solve map).
#include <filesystem>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "gerosim/solver/pump_model.hpp"

namespace gerosim::solver {

/// One grid point, with the keys of its JSON summary.
struct MapRow {
  double speed_rpm = 0, delivery_pressure_bar = 0;  ///< as asked (gauge)
  std::string failure;                              ///< empty: solved
  double delivery_flow_lpm = 0, volumetric_efficiency = 0, hydromechanical_efficiency = 0, total_efficiency = 0;
  double shaft_torque_Nm = 0, friction_torque_Nm = 0, shaft_power_W = 0;
};
MapRow map_row(const Result& result, double asked_pressure_bar);
/// One line of JSON (the resume journal's format) and back; from_json throws InputError naming
/// what is missing.
std::string map_row_json(const MapRow& row);
MapRow map_row_from_json(const std::string& line);

/// map.csv, map.json and efficiency_map.svg (contours of the three efficiencies and of the shaft
/// torque over speed and pressure, iso-lines labelled, the computed points marked).
/// `operating` (speed rpm, delivery pressure bar gauge), if given, is marked as the design point.
void write_map_outputs(const std::filesystem::path& folder, const std::vector<double>& speeds_rpm,
                       const std::vector<double>& pressures_bar, const std::vector<MapRow>& rows,
                       std::optional<std::pair<double, double>> operating = std::nullopt);

}  // namespace gerosim::solver
