// The steady-periodic driver's pieces that have closed forms: the cycle means' extrapolated
// change, the delivery volume's decay, the line's geometric mode (solver/src/steady/). The
// driver itself is checked end to end by the solver and mechanics tests (every memory's runs).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../../solver/src/steady/memories.hpp"
#include "../../solver/src/steady/steady_periodic.hpp"

using gerosim::solver::steady::CycleMeans;
using gerosim::solver::steady::DeliveryVolume;
using gerosim::solver::steady::LineStart;

TEST(CycleMeans, TheChangeLeftOfAGeometricHistoryIsTheLastButOneMeansDistanceFromItsLimit) {
  // h_k = L + A r^k: the last change over (1 - r) sums every change from h_(n-2) on.
  const double limit = 5.0, amplitude = 2.0, ratio = 0.6;
  std::vector<double> h;
  for (int k = 0; k < 6; ++k) h.push_back(limit + amplitude * std::pow(ratio, k));
  const double scale = 0.5;
  EXPECT_NEAR(CycleMeans::remaining(h, scale), (h[4] - limit) / scale, 1e-12);
  EXPECT_GT(CycleMeans::remaining(h, scale), (h[5] - limit) / scale) << "a bound, never below the true error";
  // Two means only: no ratio yet, the last change itself.
  EXPECT_DOUBLE_EQ(CycleMeans::remaining({1.0, 1.5}, 1.0), 0.5);
  // An oscillating history takes no ratio (clamped to 0); a growing one is nearly endless (0.999).
  EXPECT_DOUBLE_EQ(CycleMeans::remaining({0.0, 1.0, 0.5}, 1.0), 0.5);
  EXPECT_NEAR(CycleMeans::remaining({0.0, 1.0, 3.0}, 1.0), 2.0 / 0.001, 1e-6);
}

TEST(DeliveryVolume, DecaysByTheExponentialOfTheCycleOverItsTimeConstant) {
  // C = 1e-12 m3/Pa, R = 2e10 Pa s/m3: tau = 20 ms; a 10 ms cycle leaves e^-0.5.
  EXPECT_NEAR(DeliveryVolume::decay_per_cycle(0.01, 1e-12, 2e10), std::exp(-0.5), 1e-15);
  EXPECT_EQ(DeliveryVolume::decay_per_cycle(0.01, 1e-12, 0.0), 0.0) << "no resistance: nothing to remember";
}

TEST(LineStart, TheGeometricModeOfPitchMeansGivesItsLimitAndItsErrorAtThePitchEnd) {
  // An error E(t) = E0 e^(-lambda t) (t in pitches) on a limit L: the pitch means are
  // L + E0 e^(-lambda k) (1 - e^-lambda) / lambda, and at the end of pitch n the error is E0 e^(-lambda n).
  const double limit = 40e5, e0 = 9.4e4, lambda = 0.7;
  std::vector<double> means;
  for (int k = 0; k < 5; ++k) means.push_back(limit + e0 * std::exp(-lambda * k) * -std::expm1(-lambda) / lambda);
  const auto mode = LineStart::geometric_mode(means);
  ASSERT_TRUE(mode.has_value());
  EXPECT_NEAR(mode->limit, limit, 1e-6);
  EXPECT_NEAR(mode->error_at_end, e0 * std::exp(-lambda * 5), 1e-6);
  // Fewer than five means, two modes, or a decay too slow to trust: no mode.
  EXPECT_FALSE(LineStart::geometric_mode({means.begin(), means.begin() + 4}).has_value());
  std::vector<double> two_modes;
  for (int k = 0; k < 5; ++k) two_modes.push_back(limit + 1e4 * std::pow(0.8, k) + 1e4 * std::pow(-0.5, k));
  EXPECT_FALSE(LineStart::geometric_mode(two_modes).has_value());
  std::vector<double> slow;
  for (int k = 0; k < 5; ++k) slow.push_back(limit + 1e4 * std::pow(0.95, k));
  EXPECT_FALSE(LineStart::geometric_mode(slow).has_value());
}
