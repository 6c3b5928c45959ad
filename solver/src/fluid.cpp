#include "gerosim/solver/fluid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "gerosim/core/error.hpp"
#include "gerosim/core/ranges.hpp"

namespace gerosim::solver {

namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw InputError("fluid properties: " + what);
}
// softplus(x) = ln(1 + e^x) and its derivative, without overflow.
double softplus(double x) { return x > 30 ? x : std::log1p(std::exp(x)); }
double logistic(double x) { return x > 30 ? 1.0 : x < -30 ? std::exp(x) : 1 / (1 + std::exp(-x)); }
}  // namespace

void FluidProperties::check() const {
  // The same ranges as the operating file's (gerosim/core/ranges.hpp): nothing it accepts fails here.
  require(ranges::density_kg_m3.contains(density_kg_m3),
          fmt::format("density_kg_m3 = {}: expected {}", density_kg_m3, ranges::density_kg_m3.text()));
  require(reference_pressure_Pa > 0, fmt::format("reference pressure {} Pa must be > 0", reference_pressure_Pa));
  require(ranges::bulk_modulus_GPa.contains(bulk_modulus_Pa / 1e9),
          fmt::format("bulk modulus {} GPa: expected {}", bulk_modulus_Pa / 1e9, ranges::bulk_modulus_GPa.text()));
  require(ranges::viscosity_Pa_s.contains(viscosity_Pa_s),
          fmt::format("viscosity_Pa_s = {}: expected {}", viscosity_Pa_s, ranges::viscosity_Pa_s.text()));
  require(air_fraction >= 0 && air_fraction < 0.5, fmt::format("air_fraction = {} must be in [0, 0.5)", air_fraction));
  require(polytropic_exponent >= 1 && polytropic_exponent <= 1.4,
          fmt::format("polytropic_exponent = {} must be in [1, 1.4]", polytropic_exponent));
  require(saturation_pressure_Pa > 0 && saturation_pressure_Pa < reference_pressure_Pa,
          fmt::format("saturation pressure {} Pa must be > 0 and below the reference pressure", saturation_pressure_Pa));
  require(cavitation_bulk_modulus_Pa > 0, "cavitation bulk modulus must be > 0");
  require(cavitation_width_Pa > 0 && cavitation_width_Pa < saturation_pressure_Pa,
          "cavitation width must be > 0 and below the saturation pressure");
}

FluidProperties iso_vg_oil(int grade, double temperature_C) {
  double nu40 = 0, nu100 = 0;  // mm^2/s
  switch (grade) {
    case 32: nu40 = 32, nu100 = 5.4; break;
    case 46: nu40 = 46, nu100 = 6.8; break;
    case 68: nu40 = 68, nu100 = 8.7; break;
    default: throw InputError(fmt::format("ISO VG {} is not a known preset: use 32, 46 or 68", grade));
  }
  if (temperature_C < -20 || temperature_C > 150)
    throw InputError(fmt::format("temperature {} degC is outside the presets' range -20..150 degC", temperature_C));
  // Walther (ASTM D341): log10 log10(nu + 0.7) = A - B log10(T), T in kelvin.
  auto ww = [](double nu) { return std::log10(std::log10(nu + 0.7)); };
  const double t40 = std::log10(313.15), t100 = std::log10(373.15);
  const double B = (ww(nu40) - ww(nu100)) / (t100 - t40), A = ww(nu40) + B * t40;
  const double nu = std::pow(10.0, std::pow(10.0, A - B * std::log10(temperature_C + 273.15))) - 0.7;
  FluidProperties p;
  p.name = fmt::format("ISO VG {} mineral oil at {} degC", grade, temperature_C);
  p.density_kg_m3 = 870.0 / (1 + 6.5e-4 * (temperature_C - 15));
  p.viscosity_Pa_s = nu * 1e-6 * p.density_kg_m3;
  p.temperature_C = temperature_C;
  return p;
}

Fluid::Fluid(const FluidProperties& properties) : p_(properties) {
  p_.check();
  const double x = p_.air_fraction;
  rho_gas_ref_ = 1.2 * p_.reference_pressure_Pa / 1e5;  // air at about 20 degC
  chi_ = x * rho_gas_ref_ / (x * rho_gas_ref_ + (1 - x) * p_.density_kg_m3);
  v_ref_ = 1 / p_.density_kg_m3;
}

double Fluid::specific_volume(double p, double& dv_dp) const {
  const double liquid = (1 - chi_) / p_.density_kg_m3 * std::exp(-(p - p_.reference_pressure_Pa) / p_.bulk_modulus_Pa);
  double v = liquid;
  dv_dp = -liquid / p_.bulk_modulus_Pa;
  if (chi_ > 0) {
    const double ratio = std::max(p, 1.0) / p_.reference_pressure_Pa;
    const double gas = chi_ / rho_gas_ref_ * std::pow(ratio, -1 / p_.polytropic_exponent);
    v += gas;
    dv_dp += -gas / (p_.polytropic_exponent * std::max(p, 1.0));
  }
  // Vapour: appears below p_sat and, like a gas, grows without bound as p -> 0, so that a
  // chamber cut off from suction can expand indefinitely at a positive pressure.
  const double w = p_.cavitation_width_Pa, psat = p_.saturation_pressure_Pa;
  const double x = (psat - p) / w;
  // Far above p_sat the vapour terms are below e^-60 of the liquid's: adding them changes no
  // bit of v or dv/dp, so their exp and log1p are skipped (most chambers, most of the time).
  if (x < -60) return v;
  const double scale = v_ref_ * w / p_.cavitation_bulk_modulus_Pa;
  const double q = std::max(p, 1e-3);
  const double amount = scale * softplus(x);
  v += amount * psat / q;
  dv_dp += -scale * logistic(x) / w * psat / q - amount * psat / (q * q);
  return v;
}

double Fluid::gas_volume_fraction(double p) const {
  double dv;
  const double v = specific_volume(p, dv);
  const double liquid = (1 - chi_) / p_.density_kg_m3 * std::exp(-(p - p_.reference_pressure_Pa) / p_.bulk_modulus_Pa);
  return std::clamp(1 - liquid / v, 0.0, 1.0);
}

double Fluid::density(double p) const {
  double dv;
  return 1 / specific_volume(p, dv);
}

double Fluid::bulk_modulus(double p) const {
  double dv;
  const double v = specific_volume(p, dv);
  return -v / dv;
}

void Fluid::density_and_derivative(double p, double& rho, double& drho_dp) const {
  double dv;
  const double v = specific_volume(p, dv);
  rho = 1 / v;
  drho_dp = -dv / (v * v);
}

}  // namespace gerosim::solver
