#pragma once
// What every part of one steady-periodic run reads: the pump, its model and operating point, the
// ODE built from them, and the times and flows derived once (pump_model.cpp's solve()).
#include <algorithm>
#include <vector>

#include "../pump_ode.hpp"
#include "gerosim/solver/pump_model.hpp"

namespace gerosim::solver::steady {

using detail::PumpOde;

struct RunContext {
  RunContext(const GeometryModel& g, const ModelParameters& m, const OperatingPoint& p, const SolveOptions& o, PumpOde& e)
      : geometry(g), model(m), point(p), options(o), ode(e), fluid(e.fluid()), zo(g.chambers()),
        cycle_s(g.period_deg() / (6 * p.speed_rpm)), pitch_s(cycle_s / zo),
        q_theoretical(g.displacement_m3_per_rev() * p.speed_rpm / 60),
        fixed_pressures(p.delivery_pressure_Pa_abs && !p.inlet_orifice_area_m2 && !e.line()) {}
  const GeometryModel& geometry;
  const ModelParameters& model;
  const OperatingPoint& point;
  const SolveOptions& options;
  PumpOde& ode;
  const Fluid& fluid;
  const int zo;                  ///< chambers
  const double cycle_s;          ///< one outer-rotor revolution (the table's period)
  const double pitch_s;          ///< one chamber pitch
  const double q_theoretical;    ///< m3/s at the nominal displacement
  /// Both port pressures held: the pump then remembers nothing but its chamber pressures.
  const bool fixed_pressures;
};

/// The delivery side behind a load orifice: the delivery volume and the chambers that may open
/// to it (each at its largest volume). Its mean pressure relaxes with the time constant C R.
class DeliverySide {
public:
  explicit DeliverySide(const RunContext& run) : run_(run) {
    for (int k = 0; k < run.zo; ++k) {
      double largest = 0;
      for (int i = 0; i < 64; ++i) largest = std::max(largest, run.geometry.at(k, run.geometry.period_deg() * i / 64).volume_m3);
      chamber_volumes_m3_ += largest;
    }
  }
  /// C (m3/Pa) at a pressure.
  double compliance(double pressure_Pa) const {
    return (run_.model.delivery_port_volume_m3 + chamber_volumes_m3_) / run_.fluid.bulk_modulus(pressure_Pa);
  }
  /// C R with R = 2 (pd - ps) / Q, the turbulent orifice's resistance at the theoretical flow and
  /// the start's delivery pressure: an upper bound (its laminar law and the leakage are faster).
  double time_constant(double compliance_m3_per_Pa, double delivery_start_Pa) const {
    return compliance_m3_per_Pa * 2 * (delivery_start_Pa - run_.point.suction_pressure_Pa_abs) / std::max(run_.q_theoretical, 1e-15);
  }

private:
  const RunContext& run_;
  double chamber_volumes_m3_ = 0;
};

}  // namespace gerosim::solver::steady
