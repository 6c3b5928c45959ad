// gerosim as a library: build a G78 table from its case in memory, solve one operating point,
// print the flow (docs/api.md walks through it).
#include <cstdio>
#include <exception>

#include "gerosim/core/error.hpp"
#include "gerosim/geometry/case_file.hpp"
#include "gerosim/geometry/pump.hpp"
#include "gerosim/geometry/table_build.hpp"
#include "gerosim/solver/pump_model.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: solve_one CASE.toml\n");
    return 2;
  }
  try {
    // Geometry: the case names the CAD files; the table holds every chamber's features over angle.
    const gerosim::geometry::Case c = gerosim::geometry::load_case(argv[1]);
    const gerosim::geometry::Pump pump(c.design);
    gerosim::geometry::BuildOptions options;
    options.angle_steps = 360;
    const gerosim::table::Table table = gerosim::geometry::build_table(pump, options);

    // Solver: the table, the model (defaults: ISO-like mineral oil, lubrication tip gaps, the
    // faces' Reynolds films) and one operating point.
    const gerosim::solver::GeometryModel geometry(table);
    gerosim::solver::ModelParameters model;
    gerosim::solver::OperatingPoint point;
    point.speed_rpm = 1500;
    point.delivery_pressure_Pa_abs = 11e5;  // absolute: 10 bar gauge
    const gerosim::solver::Result r = gerosim::solver::solve(geometry, model, point);
    std::printf("%.0f rpm, %.1f bar: delivery %.4f L/min of %.4f (volumetric %.4f, hydromechanical %.4f), shaft torque %.4f N m\n",
                point.speed_rpm, r.delivery_pressure_mean_bar, r.delivery_flow_lpm, r.theoretical_flow_lpm,
                r.volumetric_efficiency, r.hydromechanical_efficiency, r.shaft_torque_Nm);
    return 0;
  } catch (const gerosim::Error& e) {
    std::fprintf(stderr, "solve_one: %s\n", e.what());
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "solve_one: %s\n", e.what());
    return 1;
  }
}
