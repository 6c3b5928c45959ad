#pragma once
// Starting a moving outer rotor near its periodic orbit (pump_model.cpp's solve): where to put
// its centre at the start, and how to extrapolate its approach to the orbit from samples taken
// once per chamber pitch.
#include <optional>

#include "gerosim/solver/journal_bearing.hpp"
#include "gerosim/solver/pump_model.hpp"

namespace gerosim::solver {

/// The bearing's steady position under the cycle-mean pressure force on the outer rotor, each
/// chamber at the delivery pressure where it opens more to delivery than to suction and at the
/// suction pressure elsewhere (Pa); the bore centre when the bearing cannot carry that load.
Vec steady_start(const GeometryModel& geometry, const JournalBearing& bearing, double suction_Pa, double delivery_Pa,
                 double outer_speed_rad_s, double viscosity_Pa_s);

/// Near a periodic orbit whose period is a chamber pitch, the centre's differences between
/// successive pitches, d_j = X_(j+1) - X_j, follow a linear map: d_(j+1) = M d_j (M the
/// linearised pitch-to-pitch map, a 2 x 2 matrix: the bearing's decay turns as it shrinks). M is
/// fitted exactly from three differences, and the remaining approach is the geometric series
/// sum_(k>=1) M^k d2 = M (1 - M)^-1 d2.
struct PitchExtrapolation {
  Vec step{0, 0};        ///< to add to the last sample: the extrapolated orbit point minus it (m)
  double per_pitch = 1;  ///< M's spectral radius: how much of an error is left after a pitch
};
/// Empty when the differences do not decay like one linear map (a spectral radius of 0.8 or more,
/// or a step far beyond what such a decay would leave).
std::optional<PitchExtrapolation> extrapolate_pitch_samples(const Vec& d0, const Vec& d1, const Vec& d2);

}  // namespace gerosim::solver
