#include "rotor_orbit.hpp"

#include <algorithm>
#include <cmath>

#include "gerosim/core/error.hpp"

namespace gerosim::solver {

Vec steady_start(const GeometryModel& geometry, const JournalBearing& bearing, double suction_Pa, double delivery_Pa,
                 double outer_speed_rad_s, double viscosity_Pa_s) {
  Vec mean{0, 0};
  constexpr int samples = 64;
  for (int i = 0; i < samples; ++i) {
    const double angle = geometry.period_deg() * i / samples;
    for (int k = 0; k < geometry.chambers(); ++k) {
      const GeometryModel::At at = geometry.at(k, angle, 0, 0, GeometryModel::Coefficients::outer_force);
      const double p = at.area_m2[1] > at.area_m2[0] ? delivery_Pa : suction_Pa;
      for (int c = 0; c < 2; ++c) mean[c] += p * at.force_outer_m2[c] / samples;
    }
  }
  try {
    return bearing.steady_position({-mean[0], -mean[1]}, outer_speed_rad_s, viscosity_Pa_s);
  } catch (const NumericalError&) {
    return {0, 0};  // the guessed pressures overload the film: the run will find the rotor's place
  }
}

std::optional<PitchExtrapolation> extrapolate_pitch_samples(const Vec& d0, const Vec& d1, const Vec& d2) {
  // M [d0 d1] = [d1 d2]; with d0 and d1 (nearly) parallel, one real mode: M = r I.
  const double det = d0[0] * d1[1] - d1[0] * d0[1];
  const double n0 = std::hypot(d0[0], d0[1]), n1 = std::hypot(d1[0], d1[1]), n2 = std::hypot(d2[0], d2[1]);
  if (!(n0 > 0 && n1 > 0 && std::isfinite(n2))) return std::nullopt;
  double m[4];  // row-major
  if (std::abs(det) > 1e-6 * n0 * n1) {
    const double inverse[4] = {d1[1] / det, -d1[0] / det, -d0[1] / det, d0[0] / det};  // of [d0 d1]
    m[0] = d1[0] * inverse[0] + d2[0] * inverse[2], m[1] = d1[0] * inverse[1] + d2[0] * inverse[3];
    m[2] = d1[1] * inverse[0] + d2[1] * inverse[2], m[3] = d1[1] * inverse[1] + d2[1] * inverse[3];
  } else {
    const double r = (d2[0] * d1[0] + d2[1] * d1[1]) / (n1 * n1);
    m[0] = m[3] = r, m[1] = m[2] = 0;
  }
  const double trace = m[0] + m[3], determinant = m[0] * m[3] - m[1] * m[2];
  const double discriminant = trace * trace - 4 * determinant;
  const double radius = discriminant < 0 ? std::sqrt(std::max(determinant, 0.0))
                                         : 0.5 * std::max(std::abs(trace + std::sqrt(discriminant)),
                                                          std::abs(trace - std::sqrt(discriminant)));
  if (!(radius < 0.8)) return std::nullopt;
  // step = M (1 - M)^-1 d2
  const double a[4] = {1 - m[0], -m[1], -m[2], 1 - m[3]}, det_a = a[0] * a[3] - a[1] * a[2];
  const Vec w{(a[3] * d2[0] - a[1] * d2[1]) / det_a, (-a[2] * d2[0] + a[0] * d2[1]) / det_a};
  PitchExtrapolation e;
  e.step = {m[0] * w[0] + m[1] * w[1], m[2] * w[0] + m[3] * w[1]};
  e.per_pitch = radius;
  // A map this contracting leaves at most about |d2| r / (1 - r); far more means the fit is not
  // the dynamics (a transient of another kind still running).
  if (!(std::hypot(e.step[0], e.step[1]) <= 4 * n2 * radius / (1 - radius) + 1e-15)) return std::nullopt;
  return e;
}

}  // namespace gerosim::solver
