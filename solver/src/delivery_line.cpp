#include "gerosim/solver/delivery_line.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "gerosim/core/error.hpp"

namespace gerosim::solver {

namespace {
constexpr double pi = 3.14159265358979323846;
// Trikha (1975), J. Fluids Eng. 97: W(tau) ~ sum m_i exp(-n_i tau), tau = 4 nu t / D^2, a fit
// of Zielke's (1968) weighting function for laminar unsteady friction.
constexpr double trikha_m[3] = {40.0, 8.1, 1.0};
constexpr double trikha_n[3] = {8000.0, 200.0, 26.4};
}  // namespace

void LineParameters::check() const {
  auto fail = [](const std::string& what) { throw InputError("delivery line: " + what); };
  if (!(length_m > 0) || !(diameter_m > 0)) fail(fmt::format("length {} m and diameter {} m must be > 0", length_m, diameter_m));
  if (segments < 20 || segments > 2000) fail(fmt::format("segments = {} must be 20 to 2000", segments));
  if (wall_modulus_Pa < 0 || (wall_modulus_Pa > 0 && !(wall_thickness_m > 0)))
    fail("a compliant wall needs a positive thickness and modulus (modulus 0: rigid wall)");
  if (sensor_position_m < 0 || sensor_position_m > length_m)
    fail(fmt::format("sensor position {} m is outside the line (0 to {} m)", sensor_position_m, length_m));
}

DeliveryLine::DeliveryLine(const LineParameters& parameters, const FluidProperties& fluid)
    : p_(parameters), fluid_(fluid), law_(fluid) {
  p_.check();
  area_ = pi * p_.diameter_m * p_.diameter_m / 4;
  dx_ = p_.length_m / p_.segments;
  // Korteweg: the wall's hoop compliance softens the fluid, 1/K_eff = 1/K(p) + D / (E s).
  wall_ = p_.wall_modulus_Pa > 0 ? p_.diameter_m / (p_.wall_modulus_Pa * p_.wall_thickness_m) : 0.0;
  wave_speed_ = wave_speed_m_s(fluid_.reference_pressure_Pa);
  inertance_ = fluid_.density_kg_m3 * dx_ / area_;
  resistance_ = 128 * fluid_.viscosity_Pa_s * dx_ / (pi * std::pow(p_.diameter_m, 4));
  nu_ = fluid_.viscosity_Pa_s / fluid_.density_kg_m3;
}

double DeliveryLine::wave_speed_m_s(double pressure) const {
  const double k_eff = 1.0 / (1.0 / law_.bulk_modulus(pressure) + wall_);
  return std::sqrt(k_eff / law_.density(pressure));
}

double DeliveryLine::node_compliance(double pressure) const {
  return area_ * dx_ * (1.0 / law_.bulk_modulus(pressure) + wall_);
}

double DeliveryLine::poiseuille_drop_Pa(double q) const {
  return 128 * fluid_.viscosity_Pa_s * p_.length_m * q / (pi * std::pow(p_.diameter_m, 4));
}

double DeliveryLine::rhs(double inlet_pressure, double outlet_flow, const double* y, double* ydot) const {
  const int n = p_.segments;
  const double rate = 4 * nu_ / (p_.diameter_m * p_.diameter_m);  // 1/s: tau = rate t
  for (int i = 0; i < n; ++i) {
    const double* s = y + states_per_segment * i;
    double* d = ydot + states_per_segment * i;
    const double upstream = i == 0 ? inlet_pressure : y[states_per_segment * i - 1];
    const double q = s[0];
    // Momentum: (rho dx / A) dq/dt = dp - R q - (unsteady laminar friction, Zielke/Trikha):
    // 16 mu / D^2 * sum y_j per unit length, with y_j' = m_j dV/dt - n_j rate y_j.
    const double unsteady = p_.frequency_dependent_friction
                                ? 16 * fluid_.viscosity_Pa_s / (p_.diameter_m * p_.diameter_m) * dx_ * (s[1] + s[2] + s[3])
                                : 0.0;
    d[0] = (upstream - s[4] - resistance_ * q - unsteady) / inertance_;
    const double dvdt = d[0] / area_;
    for (int j = 0; j < 3; ++j)
      d[1 + j] = p_.frequency_dependent_friction ? trikha_m[j] * dvdt - trikha_n[j] * rate * s[1 + j] : 0.0;
    // Continuity at the segment's downstream node, whose volume reaches half-way to the next
    // node: only half a cell at the closed far end (second-order accurate standing waves; a
    // whole cell there would make the line act 1/(2N) longer).
    const double leaving = i == n - 1 ? outlet_flow : y[states_per_segment * (i + 1)];
    const double compliance = node_compliance(s[4]);
    d[4] = (q - leaving) / (i == n - 1 ? 0.5 * compliance : compliance);
  }
  return y[0];
}

double DeliveryLine::sensor_pressure(double inlet_pressure, const double* y) const {
  const double x = p_.sensor_position_m / dx_;  // node i sits at (i + 1) dx; the inlet at 0
  const int i = std::clamp(static_cast<int>(std::floor(x)), 0, p_.segments - 1);
  const double s = x - i;
  const double a = i == 0 ? inlet_pressure : y[states_per_segment * i - 1];
  const double b = y[states_per_segment * (i + 1) - 1];
  return a + s * (b - a);
}

void DeliveryLine::steady_state(double q, double outlet_pressure, double* y) const {
  const int n = p_.segments;
  for (int i = 0; i < n; ++i) {
    double* s = y + states_per_segment * i;
    s[0] = q, s[1] = s[2] = s[3] = 0;
    s[4] = outlet_pressure + resistance_ * q * (n - 1 - i);
  }
}

void DeliveryLine::shift_steady(double dp_inlet, double dq, double* y) const {
  for (int i = 0; i < p_.segments; ++i) {
    double* s = y + states_per_segment * i;
    s[0] += dq;
    s[4] += dp_inlet - resistance_ * dq * (i + 1);
  }
}

std::string DeliveryLine::component_name(std::size_t i) const {
  const std::size_t segment = i / states_per_segment, part = i % states_per_segment;
  static const char* names[] = {"q", "friction0", "friction1", "friction2", "p"};
  return fmt::format("line_{}{}", names[part], segment);
}

}  // namespace gerosim::solver
