#pragma once
// Hydraulic fluid: mineral oil with entrained air and vapour cavitation (docs/theory-solver.md).
// SI units throughout: Pa (absolute), kg/m^3, Pa s.
//
// The law is written as the specific volume v(p) = 1/rho(p), a sum of smooth terms, so that the
// density is exactly consistent with the effective bulk modulus K = -v / (dv/dp) (mass is
// conserved through cavitation) and has no kink (BDF integrators fail on hard clamps):
//   v(p) = (1 - chi) / rho_l(p) + chi / rho_g(p) + v_cav(p)
//   rho_l(p) = rho_ref exp((p - p_ref) / K_l)        liquid with constant bulk modulus K_l
//   rho_g(p) = rho_g,ref (p / p_ref)^(1/n)            entrained (undissolved) air, polytropic n
//   v_cav(p) = v_ref (dp_cav / K_cav) softplus((p_sat - p) / dp_cav) p_sat / p
// chi is the air mass fraction that gives the air volume fraction at p_ref. Below the saturation
// pressure p_sat the vapour term makes the mixture soft (bulk modulus about K_cav), so a chamber
// cut off from suction expands at almost constant pressure just below p_sat instead of driving
// the pressure negative; the factor p_sat / p makes the vapour volume grow without bound as
// p -> 0 (like a gas), so the pressure stays positive however far such a chamber expands.
#include <string>

namespace gerosim::solver {

struct FluidProperties {
  std::string name = "mineral oil";
  double density_kg_m3 = 860;        ///< liquid density at the reference pressure
  double reference_pressure_Pa = 1e5;  ///< absolute, 1 bar
  double bulk_modulus_Pa = 1.5e9;    ///< liquid (isothermal secant) bulk modulus K_l
  double viscosity_Pa_s = 0.02;      ///< dynamic viscosity mu
  double air_fraction = 0;           ///< entrained air volume fraction at the reference pressure
  double polytropic_exponent = 1.0;  ///< air: 1 isothermal, 1.4 adiabatic
  double saturation_pressure_Pa = 0.2e5;  ///< absolute; vapour cavitation below it
  double cavitation_bulk_modulus_Pa = 2e4;  ///< K_cav, bulk modulus of the cavitating mixture
  double cavitation_width_Pa = 2e3;  ///< dp_cav, pressure band over which vapour appears
  double temperature_C = 40;         ///< informative (presets use it for viscosity and density)
  /// Throws InputError naming the first value that is out of range.
  void check() const;
};

/// ISO VG 32, 46 and 68 mineral hydraulic oils at a temperature (docs/theory-solver.md cites
/// the sources): kinematic viscosity at 40 and 100 degC from ISO 3448 mid-points and typical
/// data sheets (viscosity index ~100), interpolated in temperature with the Walther equation of
/// ASTM D341; density 870 kg/m^3 at 15 degC with expansion 6.5e-4 /K; K_l = 1.5 GPa.
/// Throws InputError for an unknown grade or a temperature outside -20..150 degC.
FluidProperties iso_vg_oil(int grade, double temperature_C);

class Fluid {
public:
  explicit Fluid(const FluidProperties& properties);
  const FluidProperties& properties() const { return p_; }
  double density(double p) const;          ///< kg/m^3 at absolute pressure p (Pa)
  double bulk_modulus(double p) const;     ///< effective K = rho dp/drho (Pa)
  /// d(rho)/dp = rho / K, returned with rho for the pressure build-up equation.
  void density_and_derivative(double p, double& rho, double& drho_dp) const;
  double viscosity() const { return p_.viscosity_Pa_s; }
  /// Volume fraction of entrained air and vapour together at absolute pressure p (0 .. 1).
  double gas_volume_fraction(double p) const;

private:
  FluidProperties p_;
  double chi_ = 0, rho_gas_ref_ = 1, v_ref_ = 0;
  double specific_volume(double p, double& dv_dp) const;
};

}  // namespace gerosim::solver
