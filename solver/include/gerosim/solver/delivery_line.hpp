#pragma once
// The delivery pipe from the pump's delivery port to its load (paper section 3: pump, 1-D
// delivery line, sharp orifice): a distributed-parameter line of N segments on a staggered
// grid (flow through each segment, pressure at its downstream end), with the fluid law of the
// chambers (liquid, entrained air, vapour) and the wall compliance in the wave speed (Korteweg), laminar Hagen-Poiseuille friction and the frequency-dependent
// part of laminar friction by Trikha's three-exponential fit of Zielke's weighting function
// (docs/theory-solver.md).
#include <string>
#include <vector>

#include "gerosim/solver/fluid.hpp"

namespace gerosim::solver {

struct LineParameters {
  double length_m = 1.0;
  double diameter_m = 0.01;            ///< inner diameter
  double wall_thickness_m = 0.0015;
  double wall_modulus_Pa = 210e9;      ///< Young's modulus of the wall (0: a rigid wall)
  double sensor_position_m = 0.5;      ///< distance of the pressure sensor from the delivery port
  int segments = 40;                   ///< >= 20
  bool frequency_dependent_friction = true;
  void check() const;                  ///< throws InputError naming the value
};

class DeliveryLine {
public:
  DeliveryLine(const LineParameters& parameters, const FluidProperties& fluid);
  /// States per segment: flow (m3/s), three unsteady-friction states (m/s), end pressure (Pa).
  static constexpr std::size_t states_per_segment = 5;
  std::size_t size() const { return states_per_segment * static_cast<std::size_t>(p_.segments); }
  /// ydot of the line for an inlet pressure and the flow leaving its far end (both given by the
  /// neighbours: the pump's delivery port and the load). Returns the flow entering the line.
  double rhs(double inlet_pressure_Pa, double outlet_flow_m3_s, const double* y, double* ydot) const;
  double outlet_pressure(const double* y) const { return y[size() - 1]; }
  double inlet_flow(const double* y) const { return y[0]; }
  /// Pressure at the sensor, linear between the nodes either side of it (the inlet node is
  /// the delivery port pressure).
  double sensor_pressure(double inlet_pressure_Pa, const double* y) const;
  /// Rest state carrying a steady flow q to an outlet pressure (Hagen-Poiseuille profile).
  void steady_state(double q_m3_s, double outlet_pressure_Pa, double* y) const;
  /// Wave speed at an absolute pressure (Korteweg with the fluid law of the chambers: entrained
  /// air and vapour soften the oil at low pressure); without an argument at the reference
  /// pressure (1 bar abs).
  double wave_speed_m_s() const { return wave_speed_; }
  double wave_speed_m_s(double pressure_Pa) const;
  /// Moves a state along the line's steady states: every flow by dq, the pressures so that the
  /// inlet's changes by dp_inlet and the Hagen-Poiseuille gradient follows the flow.
  void shift_steady(double dp_inlet_Pa, double dq_m3_s, double* y) const;
  /// The line's compliance (m3/Pa) at a uniform pressure: its nodes' (the far end's half node
  /// included, the inlet node being the delivery port's).
  double compliance_m3_per_Pa(double pressure_Pa) const { return node_compliance(pressure_Pa) * (p_.segments - 0.5); }
  /// Laminar steady pressure drop for a flow: 128 mu L q / (pi D^4).
  double poiseuille_drop_Pa(double q_m3_s) const;
  const LineParameters& parameters() const { return p_; }
  std::string component_name(std::size_t i) const;

private:
  LineParameters p_;
  FluidProperties fluid_;
  Fluid law_;  // the chambers' fluid law: the node compliance follows K(p)
  double wall_ = 0;  // the wall's hoop compliance D / (E s), 1/Pa
  double area_ = 0, dx_ = 0, wave_speed_ = 0, inertance_ = 0, resistance_ = 0, nu_ = 0;
  double node_compliance(double pressure_Pa) const;  // A dx / K_eff(p), m3/Pa
};

}  // namespace gerosim::solver
