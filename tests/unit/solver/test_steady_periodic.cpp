// The steady-periodic driver's pieces (solver/src/steady/): the cycle means' extrapolated change,
// the delivery volume's decay and the line's geometric mode against closed forms; the held
// chambers' and the rotor's verdicts on states made for the purpose. The driver itself is
// checked end to end by the solver and mechanics tests (every memory's runs).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "../../../solver/src/steady/memories.hpp"
#include "../../../solver/src/steady/steady_periodic.hpp"
#include "../geometry/generated_pump.hpp"
#include "gerosim/geometry/table_build.hpp"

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

namespace {

// The generator's G78-like pump on 64 angles: enough for the memories' bookkeeping, which reads
// only the state's layout and the model's tolerances.
const gerosim::solver::GeometryModel& small_pump() {
  static const gerosim::solver::GeometryModel model = [] {
    const gerosim::geometry::Pump pump(gerosim::test::generated_design(gerosim::geometry::GerotorParameters{}));
    gerosim::geometry::BuildOptions options;
    options.angle_steps = 64;
    return gerosim::solver::GeometryModel(gerosim::geometry::build_table(pump, options));
  }();
  return model;
}

struct PumpRun {
  explicit PumpRun(bool moving) {
    point.speed_rpm = 1000, point.suction_pressure_Pa_abs = 1e5, point.delivery_pressure_Pa_abs = 11e5;  // 10 bar across
    options.steady_tolerance = 1e-5;
    model.lateral = gerosim::solver::ModelParameters::Lateral::slot;  // the generated table has no face films
    if (moving) model.bearing = gerosim::solver::BearingParameters{}, model.micro_motion = true;  // 20 um clearance
    ode = std::make_unique<gerosim::solver::steady::PumpOde>(small_pump(), model, point);
    context = std::make_unique<gerosim::solver::steady::RunContext>(small_pump(), model, point, options, *ode);
  }
  gerosim::solver::ModelParameters model;
  gerosim::solver::OperatingPoint point;
  gerosim::solver::SolveOptions options;
  std::unique_ptr<gerosim::solver::steady::PumpOde> ode;
  std::unique_ptr<gerosim::solver::steady::RunContext> context;
};

}  // namespace

TEST(HeldChambers, MismatchIsTheLargestPressureChangeInTolerancesOfThePressureDifference) {
  // steady_tolerance x max(p_d - p_s, 1 bar) = 1e-5 x 10 bar = 10 Pa.
  const PumpRun run(false);
  gerosim::solver::steady::HeldChambers held(*run.context, 11e5);
  std::vector<double> start(run.ode->size(), 5e5), end = start;
  end[run.ode->chamber(3)] += 5;  // 0.5 tolerances
  gerosim::solver::steady::Verdict v;
  held.judge(start, end, 11e5, 0.01, v);
  EXPECT_DOUBLE_EQ(v.mismatch, 0.5);
  end[run.ode->delivery_index()] -= 20;  // 2 tolerances: the largest change decides
  held.judge(start, end, 11e5, 0.01, v);
  EXPECT_DOUBLE_EQ(v.mismatch, 2.0);
  EXPECT_EQ(v.decay, 0.0) << "pressures between held ports forget their start at once";
  // Below a bar of difference the tolerance stays 1e-5 bar: 1 Pa.
  gerosim::solver::steady::HeldChambers low(*run.context, 1.2e5);
  gerosim::solver::steady::Verdict w;
  low.judge(start, end, 1.2e5, 0.01, w);
  EXPECT_DOUBLE_EQ(w.mismatch, 20.0);
}

TEST(RotorOrbitMemory, DecayIsTheRatioOfSuccessiveMismatchesAfterAnUnknownFirstCycle) {
  // The centre's tolerance: max(1e-5 x 20 um, 1 nm) = 1 nm.
  const PumpRun run(true);
  gerosim::solver::steady::RotorOrbitMemory orbit(*run.context, 0);  // no pre-roll: the first decay is unknown (1)
  const std::size_t x = run.ode->position_index();
  std::vector<double> start(run.ode->size(), 5e5), end = start;
  start[x] = start[x + 1] = end[x] = end[x + 1] = 0;
  end[x + 1] = 3e-9;
  gerosim::solver::steady::Verdict first;
  orbit.judge(start, end, 11e5, 0.01, first);
  EXPECT_NEAR(first.mismatch, 3.0, 1e-9);
  EXPECT_EQ(first.decay, 1.0);
  EXPECT_FALSE(first.mismatch < 1 - first.decay) << "an unknown decay never accepts";
  end[x + 1] = 0.3e-9;
  gerosim::solver::steady::Verdict second;
  orbit.judge(start, end, 11e5, 0.01, second);
  EXPECT_NEAR(second.mismatch, 0.3, 1e-9);
  EXPECT_NEAR(second.decay, 0.1, 1e-9);
  EXPECT_TRUE(second.mismatch < 1 - second.decay) << "0.3 left, decaying by 0.1 per cycle: periodic";
  // A mismatch that grows is no decay at all: capped at 1.
  end[x] = 5e-9;
  gerosim::solver::steady::Verdict third;
  orbit.judge(start, end, 11e5, 0.01, third);
  EXPECT_EQ(third.decay, 1.0);
}
