// Mechanics: the finite-length journal bearing against the short-bearing (Ocvirk) closed form
// and its own inverse (mobility), the delivery line against Hagen-Poiseuille and the
// quarter-wave resonances of a pipe, and the pressure torque of the pump against the ideal
// torque dp x displacement / 2 pi.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>

#include "gerosim/core/error.hpp"
#include "gerosim/geometry/case_file.hpp"
#include "gerosim/geometry/pump.hpp"
#include "gerosim/geometry/table_build.hpp"
#include "gerosim/solver/delivery_line.hpp"
#include "gerosim/solver/journal_bearing.hpp"
#include "gerosim/solver/ode.hpp"
#include "gerosim/solver/pump_model.hpp"
#include "gerosim/solver/solver_case.hpp"
#include "gerosim_test_paths.hpp"
#include "../../../solver/src/rotor_orbit.hpp"

using namespace gerosim::solver;

namespace {
constexpr double pi = 3.14159265358979323846;
double angle_of(const Vec& v) { return std::atan2(v[1], v[0]); }
}  // namespace

TEST(JournalBearing, ShortBearingLimitMatchesOcvirk) {
  // L / D = 1/8: the short-bearing theory's range. Reynolds' cavitation condition (ours) and
  // the half-Sommerfeld film (Ocvirk's) differ little there.
  const BearingParameters p{0.03, 0.0075, 30e-6};
  const JournalBearing bearing(p);
  const double mu = 0.02, omega = 100;
  for (double eps : {0.3, 0.6, 0.8}) {
    const Vec e{eps * p.clearance_m, 0};
    const Vec f = bearing.force(e, {0, 0}, omega, mu);
    const auto [load, attitude] = ocvirk_short_bearing(p, eps, omega, mu);
    EXPECT_NEAR(std::hypot(f[0], f[1]) / load, 1.0, 0.06) << "eps " << eps;
    // The journal sits at the attitude angle from the load (-f), ahead in the sense of rotation.
    const double phi = std::remainder(angle_of(e) - angle_of({-f[0], -f[1]}), 2 * pi) * 180 / pi;
    EXPECT_NEAR(phi, attitude, 4.0) << "eps " << eps;
    // Pure squeeze: the film resists the motion (force against the velocity).
    const Vec squeeze = bearing.force(e, {0, 1e-4}, 0, mu);
    EXPECT_LT(squeeze[1], 0) << "eps " << eps;
  }
  const BearingState at_rest = bearing.state({0, 0}, {0, 0}, omega, mu);
  EXPECT_NEAR(at_rest.friction_torque_Nm, 2 * pi * mu * omega * std::pow(0.03, 3) * 0.0075 / 30e-6, 1e-12);  // Petroff
}

TEST(JournalBearing, MobilityIsTheInverseOfTheFilmForce) {
  const JournalBearing bearing({0.03, 0.01, 20e-6});
  const double mu = 0.025, omega = 90;
  for (const auto& [e, v] : std::vector<std::pair<Vec, Vec>>{
           {{5e-6, 3e-6}, {1e-4, -2e-4}}, {{-12e-6, 4e-6}, {0, 3e-4}}, {{1e-7, 0}, {-2e-5, 1e-5}}, {{0, -17e-6}, {4e-5, 0}}}) {
    const Vec f = bearing.force(e, v, omega, mu), contact = bearing.contact_force(e);
    const Vec back = bearing.velocity(e, {f[0] + contact[0], f[1] + contact[1]}, omega, mu);
    EXPECT_NEAR(back[0], v[0], 1e-6 * std::hypot(v[0], v[1]) + 1e-12);
    EXPECT_NEAR(back[1], v[1], 1e-6 * std::hypot(v[0], v[1]) + 1e-12);
  }
  // A steady journal carries its load where the mobility gives zero velocity.
  const Vec load{300, -150};
  const Vec e = bearing.steady_position(load, omega, mu);
  const Vec v = bearing.velocity(e, load, omega, mu);
  EXPECT_LT(std::hypot(v[0], v[1]), 1e-9);
  // Beyond the squeeze table (eps 0.95) the film grows as the short bearing's does and the
  // asperities carry a share; only where the journal would touch the bore is there no answer.
  EXPECT_NO_THROW(bearing.velocity({19.5e-6, 0}, load, omega, mu));                     // eps 0.975
  // Contact may press the asperities (0.8 um) flat, to eps = 1 + 4 sigma / c = 1.16, not further.
  EXPECT_THROW(bearing.velocity({23.5e-6, 0}, load, omega, mu), gerosim::NumericalError);
}

// Greenwood-Tripp's asperity pressure and its limits: none at four roughnesses and more, the
// closed form K E' F_5/2(0) at touching surfaces, smooth surfaces never in contact.
TEST(MixedLubrication, AsperityPressureIsGreenwoodTripps) {
  SurfaceParameters s;  // 0.8 um, eta beta sigma 0.04, sigma / beta 1e-3, E' 115 GPa
  const double K = 16 * std::sqrt(2.0) / 15 * pi * 0.04 * 0.04 * std::sqrt(1e-3);
  EXPECT_EQ(s.asperity_pressure_Pa(4 * 0.8e-6), 0.0);
  EXPECT_EQ(s.asperity_pressure_Pa(10e-6), 0.0);
  EXPECT_NEAR(s.asperity_pressure_Pa(0), K * 115e9 * 4.4086e-5 * std::pow(4.0, 6.804), 1e-9 * s.asperity_pressure_Pa(0));
  EXPECT_NEAR(s.asperity_pressure_Pa(0.8e-6), K * 115e9 * 4.4086e-5 * std::pow(3.0, 6.804), 1e-6);
  EXPECT_GT(s.asperity_pressure_Pa(0.4e-6), s.asperity_pressure_Pa(0.8e-6));  // more as the film thins
  s.roughness_m = 0;
  EXPECT_EQ(s.asperity_pressure_Pa(1e-9), 0.0);
}

// The two limits of the mixed bearing. Full film: a light load at speed leaves lambda far above 3,
// no contact, the film's friction alone. Boundary: a heavy load at a crawl sinks the journal into
// its asperities, which carry nearly all of it, and the friction tends to boundary_friction x load
// x R. In between, film and contact together carry the load where the old film-only bearing could
// not (it refused beyond eps 0.95), and the balance holds as a vector.
TEST(MixedLubrication, TheBearingRunsFromFullFilmToBoundaryFriction) {
  BearingParameters p{0.03, 0.01, 60e-6};
  const JournalBearing bearing(p);
  const double mu = 0.02;
  const Vec light{50, 0};
  const Vec e_light = bearing.steady_position(light, 100, mu);
  const BearingState full = bearing.state(e_light, {0, 0}, 100, mu);
  EXPECT_GT(full.film_parameter, 3);
  EXPECT_EQ(full.contact_load_N, 0.0);
  EXPECT_EQ(full.friction_torque_Nm, full.film_friction_torque_Nm);
  // 2000 N at 0.05 rad/s: the film carries 0.1 N at eps 0.95 and at most 9 N (at lambda = 1).
  const Vec heavy{0, -2000};
  const Vec e_heavy = bearing.steady_position(heavy, 0.05, mu);
  const BearingState boundary = bearing.state(e_heavy, {0, 0}, 0.05, mu);
  EXPECT_LT(boundary.film_parameter, 1);
  EXPECT_GT(boundary.contact_load_N, 0.99 * 2000);
  EXPECT_NEAR(boundary.friction_torque_Nm, 0.1 * 2000 * 0.03, 0.02 * 0.1 * 2000 * 0.03);
  // Beyond the film-only capacity at a middling speed: the vector balance.
  const Vec medium{1500, 700};
  const Vec e = bearing.steady_position(medium, 60, mu);
  const Vec film = bearing.force(e, {0, 0}, 60, mu), contact = bearing.contact_force(e);
  EXPECT_NEAR(film[0] + contact[0], medium[0], 1e-6 * 1700);
  EXPECT_NEAR(film[1] + contact[1], medium[1], 1e-6 * 1700);
  EXPECT_GT(std::hypot(e[0], e[1]) / p.clearance_m, bearing.max_eccentricity_ratio());
  // The film beyond the table continues the table's last row (no step at eps 0.95).
  const Vec below = bearing.force({0.9499 * 60e-6, 0}, {0, 0}, 60, mu), above = bearing.force({0.9501 * 60e-6, 0}, {0, 0}, 60, mu);
  EXPECT_NEAR(std::hypot(above[0], above[1]) / std::hypot(below[0], below[1]), 1.0, 0.01);
  // What no film or contact can carry is refused with the capacity.
  try {
    bearing.steady_position({1e7, 0}, 60, mu);
    ADD_FAILURE() << "no error";
  } catch (const gerosim::NumericalError& error) {
    EXPECT_NE(std::string(error.what()).find("the outer rotor would run on the bore"), std::string::npos) << error.what();
  }
}

// The hint (the last squeeze direction, which a moving rotor passes from one call to the next)
// only starts the search: from a hint near the answer (Newton's method), one far from it and
// one on the opposite side (the bracketing search), the velocity is the one found without any,
// and the hint comes back as the direction whose film force carries the load.
TEST(JournalBearing, AHintedMobilityFindsTheSameVelocityAsAFreshSearch) {
  const JournalBearing bearing({0.03, 0.01, 20e-6});
  const double mu = 0.025, omega = 90;
  for (const auto& [e, v] : std::vector<std::pair<Vec, Vec>>{
           {{5e-6, 3e-6}, {1e-4, -2e-4}}, {{-12e-6, 4e-6}, {0, 3e-4}}, {{0, -17e-6}, {4e-5, 0}}, {{14e-6, -9e-6}, {-3e-5, -6e-5}}}) {
    const Vec f = bearing.force(e, v, omega, mu);
    const Vec fresh = bearing.velocity(e, f, omega, mu);
    double found = std::numeric_limits<double>::quiet_NaN();
    bearing.velocity(e, f, omega, mu, &found);
    ASSERT_TRUE(std::isfinite(found));
    for (double offset : {0.0, 1e-3, -2e-2, 0.3, 3.0}) {
      double hint = found + offset;
      const Vec hinted = bearing.velocity(e, f, omega, mu, &hint);
      const double scale = std::hypot(fresh[0], fresh[1]);
      EXPECT_NEAR(hinted[0], fresh[0], 1e-10 * scale) << "hint offset " << offset << " rad";
      EXPECT_NEAR(hinted[1], fresh[1], 1e-10 * scale) << "hint offset " << offset << " rad";
      EXPECT_NEAR(std::remainder(hint - found, 2 * M_PI), 0.0, 1e-10) << "hint offset " << offset << " rad";
      const Vec back = bearing.force(e, hinted, omega, mu);  // the film carries the load
      EXPECT_NEAR(back[0], f[0], 1e-8 * std::hypot(f[0], f[1]));
      EXPECT_NEAR(back[1], f[1], 1e-8 * std::hypot(f[0], f[1]));
    }
  }
}

namespace {
// The line alone between a fixed inlet pressure and a prescribed outlet flow.
class LineOde : public OdeSystem {
public:
  LineOde(const DeliveryLine& line, double p_in, double q_out) : line_(line), p_in_(p_in), q_out_(q_out) {}
  std::size_t size() const override { return line_.size(); }
  int rhs(double, const double* y, double* ydot) override {
    line_.rhs(p_in_, q_out_, y, ydot);
    return 0;
  }
  std::string describe(double t, const std::vector<double>&) const override { return fmt::format("t = {}", t); }
  std::string component_name(std::size_t i) const override { return line_.component_name(i); }

private:
  const DeliveryLine& line_;
  double p_in_, q_out_;
};

FluidProperties oil(double viscosity) {
  FluidProperties f;
  f.viscosity_Pa_s = viscosity;
  return f;
}
}  // namespace

TEST(DeliveryLine, SteadyPressureDropIsHagenPoiseuille) {
  const LineParameters p{2.0, 0.008, 0.001, 210e9, 1.0, 40, true};
  const DeliveryLine line(p, oil(2.0));  // very viscous: settles in a fraction of a second
  // 20 bar of drop: 40 bar at the inlet keeps the far end well above the vapour pressure (the
  // line's nodes follow the fluid law, which cavitates there).
  const double q = 5e-5, p_in = 40e5;
  LineOde ode(line, p_in, q);
  std::vector<double> y(line.size(), 0.0);
  line.steady_state(0.0, p_in, y.data());  // at rest, all at the inlet pressure
  IntegratorOptions io;
  io.band_half_width = 5;
  io.absolute_tolerance.assign(line.size(), 1e-9);
  CvodeIntegrator integrator(ode, 0, y, io);
  const auto& end = integrator.advance(1.0);
  const double drop = p_in - line.outlet_pressure(end.data());
  EXPECT_NEAR(drop / line.poiseuille_drop_Pa(q), 1.0, 1e-5);
  EXPECT_NEAR(line.inlet_flow(end.data()) / q, 1.0, 1e-6);
  EXPECT_NEAR(line.poiseuille_drop_Pa(q), 128 * 2.0 * 2.0 * q / (pi * std::pow(0.008, 4)), 1e-6);
}

namespace {
// Peaks of the end pressure's response to the inlet pressure of a line open at the inlet
// (fixed pressure) and closed at its end (no outflow), and its gain half-way between modes.
struct Response {
  std::vector<double> peak_hz, peak_gain;
  double between_gain = 0;
};
Response resonances(const DeliveryLine& line, int modes, double f1_hz) {
  // Linearise about rest by central differences (the line is linear in its states).
  const std::size_t n = line.size();
  std::vector<double> y0(n, 0.0), f0(n), f1(n);
  line.steady_state(0, 10e5, y0.data());
  Eigen::MatrixXd jacobian(n, n);
  Eigen::VectorXd input(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> a = y0, b = y0;
    const double h = i % 5 == 4 ? 1.0 : 1e-6;
    a[i] += h, b[i] -= h;
    line.rhs(10e5, 0, a.data(), f1.data());
    line.rhs(10e5, 0, b.data(), f0.data());
    for (std::size_t r = 0; r < n; ++r) jacobian(r, i) = (f1[r] - f0[r]) / (2 * h);
  }
  line.rhs(10e5 + 1, 0, y0.data(), f1.data());
  line.rhs(10e5 - 1, 0, y0.data(), f0.data());
  for (std::size_t r = 0; r < n; ++r) input[r] = (f1[r] - f0[r]) / 2;
  auto gain = [&](double hz) {
    const Eigen::MatrixXcd a =
        std::complex<double>(0, 2 * pi * hz) * Eigen::MatrixXcd::Identity(n, n) - jacobian.cast<std::complex<double>>();
    const Eigen::VectorXcd x = a.partialPivLu().solve(input.cast<std::complex<double>>());
    return std::abs(x[n - 1]);
  };
  Response r;
  for (int mode = 1; mode <= modes; ++mode) {
    const double expected = (2 * mode - 1) * f1_hz;
    double best = 0, best_hz = 0;
    for (double step : {0.01, 0.0005}) {  // coarse over +-15 %, then fine around the best
      const double centre = best_hz > 0 ? best_hz : expected, span = best_hz > 0 ? 0.012 * expected : 0.15 * expected;
      for (double hz = centre - span; hz <= centre + span; hz += step * expected) {
        const double g = gain(hz);
        if (g > best) best = g, best_hz = hz;
      }
    }
    r.peak_hz.push_back(best_hz), r.peak_gain.push_back(best);
  }
  r.between_gain = gain(2 * f1_hz);
  return r;
}
}  // namespace

TEST(DeliveryLine, ResonancesAreTheQuarterWaveModesOfAPipeOpenAtTheInletAndClosedAtTheEnd) {
  // f_n = (2n - 1) c / 4L, c from the liquid and the wall (Korteweg).
  LineParameters p{3.0, 0.01, 0.002, 210e9, 3.0, 40, false};
  const DeliveryLine steady_friction(p, oil(0.005));
  const double c = steady_friction.wave_speed_m_s();
  const double k_eff = 1 / (1 / 1.5e9 + 0.01 / (210e9 * 0.002));
  EXPECT_NEAR(c, std::sqrt(k_eff / 860), 1e-9 * c);
  const double f1 = c / (4 * p.length_m);
  const Response plain = resonances(steady_friction, 3, f1);
  for (int mode = 1; mode <= 3; ++mode) {
    EXPECT_NEAR(plain.peak_hz[mode - 1] / ((2 * mode - 1) * f1), 1.0, 0.003) << "mode " << mode;
    EXPECT_GT(plain.peak_gain[mode - 1], 10.0) << "mode " << mode;  // a resonance, not a ripple
  }
  EXPECT_LT(plain.between_gain, 1.0);  // half-way: the closed end sees less than the inlet
  // Frequency-dependent friction (the oscillating boundary layer, here at a Womersley number
  // of about 50) damps the modes more and slows the waves by a few per cent.
  p.frequency_dependent_friction = true;
  const Response unsteady = resonances(DeliveryLine(p, oil(0.005)), 3, f1);
  for (int mode = 1; mode <= 3; ++mode) {
    EXPECT_LT(unsteady.peak_gain[mode - 1], plain.peak_gain[mode - 1]) << "mode " << mode;
    EXPECT_LT(unsteady.peak_hz[mode - 1], plain.peak_hz[mode - 1]) << "mode " << mode;
    EXPECT_GT(unsteady.peak_hz[mode - 1], 0.96 * plain.peak_hz[mode - 1]) << "mode " << mode;
  }
}

namespace {
const GeometryModel& g78_table() {
  static const GeometryModel model = [] {
    const auto c = gerosim::geometry::load_case(std::string(gerosim::test::meshes_dir) + "/g78/g78.toml");
    return GeometryModel(gerosim::geometry::build_table(gerosim::geometry::Pump(c.design), {720, 0, {}}));
  }();
  return model;
}
const SolverCase& operating() {
  static const SolverCase c = load_solver_case(std::string(gerosim::test::meshes_dir) + "/g78/g78_operating.toml");
  return c;
}
}  // namespace

// G78 in a 60 um radial clearance (service clearances of engine oil pumps are 50-75 um) at
// 120 bar: the film alone would carry at most about 1100 N at eps 0.95 against a load near
// 3000 N, and the run aborted. Now the film and the asperities carry it; the result says mixed
// lubrication, and the contact's friction is part of the bearing's.
TEST(MixedLubrication, ALoadBeyondTheFilmRunsMixedInsteadOfAborting) {
  ModelParameters m = operating().model;
  m.bearing->clearance_m = 60e-6;
  OperatingPoint point = operating().point;
  point.delivery_pressure_Pa_abs = 121e5;
  const Result r = solve(g78_table(), m, point, operating().options);
  ASSERT_TRUE(r.bearing);
  EXPECT_LT(r.bearing_min_film_parameter, 3);
  EXPECT_GT(r.bearing_contact_load_max_N, 0.0);
  EXPECT_GT(r.max_eccentricity_ratio, 0.95);
  EXPECT_GT(r.bearing_contact_friction_mean_Nm, 0.0);
  EXPECT_LT(r.bearing_contact_friction_mean_Nm, r.bearing_friction_torque_mean_Nm);
  // boundary_friction x contact load x R, averaged over the cycle: at most its value at the peak.
  EXPECT_LE(r.bearing_contact_friction_mean_Nm, 0.1 * 0.03 * r.bearing_contact_load_max_N * (1 + 1e-9));
}

TEST(PumpLoads, MeanShaftTorqueIsPressureRiseTimesDisplacementOverTwoPiWithoutLeakage) {
  ModelParameters m = operating().model;
  m.radial_leakage = m.lateral_leakage = false;
  OperatingPoint point = operating().point;
  point.delivery_pressure_Pa_abs = 11e5;
  const Result r = solve(g78_table(), m, point, operating().options);
  ASSERT_TRUE(r.forces);
  const double ideal = 10e5 * g78_table().displacement_m3_per_rev() / (2 * pi);
  // The trapped chamber's compression and expansion add a little work on top.
  EXPECT_NEAR(r.hydraulic_torque_mean_Nm / ideal, 1.0, 0.03) << r.hydraulic_torque_mean_Nm << " vs " << ideal;
  EXPECT_GT(r.shaft_bearing_load_mean_N, 0.5 * 10e5 * 0.01 * 0.02);  // about dp x b x half a diameter
  EXPECT_GT(r.outer_rotor_load_mean_N, 0.0);
}

namespace {
// G78 (0.2 mm profiles, 96 angle steps) over a 5 x 5 grid of outer-rotor displacements.
const gerosim::table::Table& position_table() {
  static const gerosim::table::Table t = [] {
    const auto c = gerosim::geometry::load_case(std::string(gerosim::test::meshes_dir) + "/g78/g78.toml");
    gerosim::geometry::BuildOptions o{180, 0, {-0.02, -0.01, 0.0, 0.01, 0.02}, {-0.02, -0.01, 0.0, 0.01, 0.02}, {}};
    return gerosim::geometry::build_table(gerosim::geometry::Pump(c.design), o);
  }();
  return t;
}
}  // namespace

TEST(MicroMotion, InterpolationOverPositionsReproducesADirectlyComputedOffGridPosition) {
  const GeometryModel model(position_table());
  auto c = gerosim::geometry::load_case(std::string(gerosim::test::meshes_dir) + "/g78/g78.toml");
  c.design.placement.outer_offset_mm = {-0.0065, 0.0031};
  const gerosim::geometry::Pump moved(c.design);
  for (int j : {0, 37, 101}) {
    const double angle = position_table().angle.values[j];
    const gerosim::geometry::Snapshot direct = moved.evaluate(angle);
    for (int k : {0, 3, 6}) {
      const GeometryModel::At at = model.at(k, angle, -6.5e-6, 3.1e-6, GeometryModel::Coefficients::all);
      const auto& f = direct.chambers[k];
      EXPECT_NEAR(at.volume_m3 * 1e9, f.volume_mm3, 2e-4 * f.volume_mm3) << j << " " << k;
      EXPECT_NEAR(at.gap_height_m * 1e3, f.gap_height_mm, 3e-4) << j << " " << k;  // 0.3 um of ~25 um
      EXPECT_NEAR(at.area_m2[1] * 1e6, f.port_area_mm2[1], 5e-3 * std::max(1.0, f.port_area_mm2[1])) << j << " " << k;
      EXPECT_NEAR(at.force_outer_m2[0] * 1e6, f.force_outer_mm2.x, 1e-3 * std::max(1.0, std::abs(f.force_outer_mm2.x)));
    }
  }
}

TEST(MicroMotion, EveryChamberAtOnceGivesAtsNumbersToTheBitWhereverTheRotorMoves) {
  // at_every_chamber keeps the features interpolated in angle at the nodes of the rotor's grid
  // cell between calls: positions within one cell, across cells, on grid lines and outside the
  // grid, other coefficients and gap forms at one angle, another angle and another table must
  // all give what a fresh at() gives for each chamber.
  const GeometryModel moving(position_table());
  const GeometryModel& fixed = g78_table();
  gerosim::table::Table scaled = position_table();  // the same grid, other numbers
  for (auto& column : scaled.columns)
    if (column.name == "volume" || column.name == "gap_height")
      for (double& v : column.data) v *= 1.01;
  const GeometryModel other(std::move(scaled));
  using C = GeometryModel::Coefficients;
  struct Call {
    const GeometryModel* model;
    double angle_deg, dx_m, dy_m;
    C coefficients;
    GapForm gaps;
    bool moving;
  };
  const double a = 37.3, b = 211.05;
  const std::vector<Call> calls = {
      {&moving, a, 1.3e-6, -2.2e-6, C::outer_force, GapForm::lubrication_relative, true},
      {&moving, a, 1.4e-6, -2.1e-6, C::outer_force, GapForm::lubrication_relative, true},   // same cell
      {&moving, a, 1.4e-6, -2.1e-6, C::all, GapForm::paper_relative, false},                // other features
      {&moving, a, 0.0, -2.1e-6, C::outer_force, GapForm::lubrication_relative, true},      // on a grid line
      {&moving, a, 0.0, 0.0, C::outer_force, GapForm::lubrication_relative, true},          // on a node
      {&moving, a, 12.5e-6, 3e-6, C::outer_force, GapForm::lubrication_relative, true},     // another cell
      {&moving, a, -19.9e-6, 19.9e-6, C::none, GapForm::lubrication_printed, true},         // a corner cell
      {&moving, a, 35e-6, -40e-6, C::outer_force, GapForm::lubrication_relative, true},     // clamped
      {&moving, b, 12.5e-6, 3e-6, C::outer_force, GapForm::lubrication_relative, true},     // another angle
      {&fixed, b, 0.0, 0.0, C::none, GapForm::lubrication_relative, false},                 // another table
      {&moving, b, 12.5e-6, 3e-6, C::outer_force, GapForm::lubrication_relative, true},     // and back
      {&other, b, 12.5e-6, 3e-6, C::outer_force, GapForm::lubrication_relative, true},      // a table like it
  };
  auto fields = [](const GeometryModel::At& a) {
    return std::vector<double>{a.volume_m3, a.dvolume_dangle_m3_per_rad, a.area_m2[0], a.area_m2[1], a.dh_m[0], a.dh_m[1],
                               a.gap_height_m, a.gap_length_m, a.wall_speed_m_per_rad, a.gap_conductance_m2,
                               a.couette_m2_per_rad, a.gap_mean_height_m, a.gap_direction[0], a.gap_direction[1],
                               a.force_inner_m2[0], a.force_inner_m2[1], a.force_outer_m2[0], a.force_outer_m2[1],
                               a.torque_inner_m3, a.torque_outer_m3, a.dvolume_dposition_m2[0], a.dvolume_dposition_m2[1]};
  };
  GeometryModel::Workspace workspace;
  for (std::size_t i = 0; i < calls.size(); ++i) {
    const Call& c = calls[i];
    std::vector<GeometryModel::At> all(static_cast<std::size_t>(c.model->chambers()));
    c.model->at_every_chamber(c.angle_deg, c.dx_m, c.dy_m, c.coefficients, c.gaps, c.moving, all.data(), workspace);
    for (int k = 0; k < c.model->chambers(); ++k) {
      const GeometryModel::At one = c.model->at(k, c.angle_deg, c.dx_m, c.dy_m, c.coefficients, c.gaps, c.moving);
      const std::vector<double> expected = fields(one), actual = fields(all[static_cast<std::size_t>(k)]);
      for (std::size_t f = 0; f < expected.size(); ++f)
        EXPECT_EQ(actual[f], expected[f]) << "call " << i << ", chamber " << k << ", field " << f;
    }
  }
  // The moving rotor's features do change across those positions (the test would pass on a
  // workspace that is never refreshed if they did not).
  std::vector<GeometryModel::At> first(8), second(8);
  const auto lubrication = GapForm::lubrication_relative;
  moving.at_every_chamber(a, -15e-6, -15e-6, C::outer_force, lubrication, true, first.data(), workspace);
  moving.at_every_chamber(a, 15e-6, 15e-6, C::outer_force, lubrication, true, second.data(), workspace);
  EXPECT_NE(first[0].gap_height_m, second[0].gap_height_m);
  EXPECT_NE(first[0].dvolume_dposition_m2[0], second[0].dvolume_dposition_m2[0]);
}

TEST(MicroMotion, TheOuterRotorSettlesOnAnOrbitInsideItsClearanceAndChangesTheLeakage) {
  const GeometryModel model(position_table());
  ModelParameters m = operating().model;
  ASSERT_TRUE(m.bearing.has_value());
  OperatingPoint point = operating().point;
  const Result fixed = solve(model, m, point, operating().options);
  m.micro_motion = true;
  const Result moving = solve(model, m, point, operating().options);
  ASSERT_TRUE(moving.bearing);
  EXPECT_LT(moving.max_eccentricity_ratio, 0.95);
  EXPECT_GT(moving.min_film_thickness_um, 0.0);
  EXPECT_LT(moving.orbit_max_displacement_um, 20.0);
  EXPECT_LT(std::abs(moving.mass_balance_error), 1e-4);
  // A massless rotor follows its load: the mean position is near the quasi-static one.
  double x = 0, y = 0, xs = 0, ys = 0;
  for (std::size_t i = 0; i < moving.last_cycle.size(); ++i) {
    x += moving.last_cycle[i].outer_centre_m[0], y += moving.last_cycle[i].outer_centre_m[1];
    xs += fixed.last_cycle[i].outer_centre_m[0], ys += fixed.last_cycle[i].outer_centre_m[1];
  }
  EXPECT_LT(std::hypot(x - xs, y - ys) / std::hypot(xs, ys), 0.1);
  // The displaced rotor changes the tip gaps and with them the leakage.
  EXPECT_GT(std::abs(moving.mean_tip_gap_um - fixed.mean_tip_gap_um), 0.5);
  EXPECT_GT(std::abs(moving.delivery_flow_lpm - fixed.delivery_flow_lpm), 0.01);
  // Without a position table there is nothing to move over.
  EXPECT_THROW(solve(g78_table(), m, point, operating().options), gerosim::InputError);
}

TEST(MicroMotion, ARunAcceptedOnItsRepeatingStateIsPeriodicToTheTolerance) {
  // A moving rotor is accepted when its pressures and centre repeat from cycle to cycle, the
  // last mismatch extrapolated over the decay measured between the last two cycles. A 100 times
  // tighter steady tolerance runs on and must land within the default's tolerances.
  // Against a load orifice the run starts six pitches early; on this coarse table (180 angles)
  // the centre settles by only a tenth per cycle, too slowly for the pre-roll's extrapolation,
  // and the run is accepted after two cycles (3.14 shaft revolutions; on the cycle means alone it
  // took four: 4.57).
  const GeometryModel model(position_table());
  ModelParameters m = operating().model;
  m.micro_motion = true;
  OperatingPoint point = operating().point;
  point.delivery_pressure_Pa_abs.reset();
  point.load_orifice_area_m2 = 1.8e-6;
  SolveOptions tight = operating().options;
  tight.steady_tolerance = operating().options.steady_tolerance / 100;
  const Result r = solve(model, m, point, operating().options), t = solve(model, m, point, tight);
  EXPECT_LT(r.revolutions, 4.0);
  EXPECT_GT(t.revolutions, r.revolutions);
  EXPECT_NEAR(r.delivery_flow_lpm, t.delivery_flow_lpm, 2e-5 * t.delivery_flow_lpm);
  const double dp_bar = t.delivery_pressure_mean_bar;
  EXPECT_NEAR(r.max_chamber_pressure_bar, t.max_chamber_pressure_bar, 3e-5 * dp_bar);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(r.mean_outer_position_um[i], t.mean_outer_position_um[i], 0.002);  // 2 nm
}

TEST(MicroMotion, ThePitchSamplesOfALinearApproachExtrapolateToItsFixedPoint) {
  // X_(j+1) - X* = A (X_j - X*): from X_0 .. X_3 the extrapolation must land on X* and report
  // A's spectral radius; a real single mode (differences along one line) too; a map that does
  // not contract enough, or samples that move away, give nothing.
  const Vec fixed{7.1e-6, -15.3e-6};
  auto samples = [&](const std::array<double, 4>& a, const Vec& start) {
    std::vector<Vec> x{start};
    for (int j = 0; j < 3; ++j) {
      const Vec e{x.back()[0] - fixed[0], x.back()[1] - fixed[1]};
      x.push_back({fixed[0] + a[0] * e[0] + a[1] * e[1], fixed[1] + a[2] * e[0] + a[3] * e[1]});
    }
    std::vector<Vec> d;
    for (int j = 0; j < 3; ++j) d.push_back({x[j + 1][0] - x[j][0], x[j + 1][1] - x[j][1]});
    return std::pair{x, d};
  };
  {  // a turning, anisotropic contraction: eigenvalues 0.275 +- 0.171i, modulus 0.3240
    const std::array<double, 4> a{0.25, -0.2, 0.15, 0.3};
    const auto [x, d] = samples(a, {fixed[0] + 1.6e-6, fixed[1] - 0.9e-6});
    const auto e = extrapolate_pitch_samples(d[0], d[1], d[2]);
    ASSERT_TRUE(e.has_value());
    EXPECT_NEAR(x[3][0] + e->step[0], fixed[0], 1e-18);
    EXPECT_NEAR(x[3][1] + e->step[1], fixed[1], 1e-18);
    EXPECT_NEAR(e->per_pitch, std::sqrt(0.25 * 0.3 + 0.2 * 0.15), 1e-9);
  }
  {  // one real mode: the start on an eigenvector of a diagonal map
    const auto [x, d] = samples({0.4, 0.0, 0.0, 0.1}, {fixed[0] + 2e-6, fixed[1]});
    const auto e = extrapolate_pitch_samples(d[0], d[1], d[2]);
    ASSERT_TRUE(e.has_value());
    EXPECT_NEAR(x[3][0] + e->step[0], fixed[0], 1e-18);
    EXPECT_NEAR(x[3][1] + e->step[1], fixed[1], 1e-18);
    EXPECT_NEAR(e->per_pitch, 0.4, 1e-12);
  }
  {  // a slow turning decay (modulus 0.9 per pitch): not taken
    const double c = 0.9 * std::cos(0.5), sn = 0.9 * std::sin(0.5);
    const auto [x, d] = samples({c, -sn, sn, c}, {fixed[0] + 1e-6, fixed[1]});
    EXPECT_FALSE(extrapolate_pitch_samples(d[0], d[1], d[2]).has_value());
  }
  // growing differences, and no movement at all
  EXPECT_FALSE(extrapolate_pitch_samples({1e-9, 0}, {2e-9, 1e-10}, {4e-9, 3e-10}).has_value());
  EXPECT_FALSE(extrapolate_pitch_samples({0, 0}, {0, 0}, {0, 0}).has_value());
}

TEST(MicroMotion, AFirstCycleAcceptedOnThePreRollsDecayIsAsPeriodicAsATighterRun) {
  // G78's micro-motion table (720 angles): the centre's pitch samples in the pre-roll decay by
  // 0.2-0.4 per pitch, the approach is extrapolated and the first cycle accepted (6 pitches and
  // a cycle: 2 shaft revolutions). A 100 times tighter tolerance runs on; the first-cycle run
  // must agree with it within the default's tolerances, at 300 and 1000 rpm. (At 3000 rpm the
  // delivery volume's ten time constants exceed 1.5 cycles: that run starts at the cycle and is
  // accepted on its means, and must agree too.)
  const auto c = gerosim::geometry::load_case(std::string(gerosim::test::meshes_dir) + "/g78/g78_micro_motion.toml");
  gerosim::geometry::BuildOptions o{c.angle_steps, 0, c.outer_dx_mm, c.outer_dy_mm, {}};
  const GeometryModel model(gerosim::geometry::build_table(gerosim::geometry::Pump(c.design), o));
  const SolverCase ripple = load_solver_case(std::string(gerosim::test::meshes_dir) + "/g78/g78_ripple.toml");
  ModelParameters m = ripple.model;
  m.micro_motion = true;
  m.line.reset();
  SolveOptions tight = ripple.options;
  tight.steady_tolerance = ripple.options.steady_tolerance / 100;
  for (double rpm : {300.0, 1000.0, 3000.0}) {
    OperatingPoint point = ripple.point;
    point.speed_rpm = rpm;
    const Result r = solve(model, m, point, ripple.options), t = solve(model, m, point, tight);
    if (rpm < 2000) {
      EXPECT_NEAR(r.revolutions, (6.0 / 8 + 1) * 8 / 7, 1e-12) << rpm << " rpm";
    }
    // At 3000 rpm the third cycle's means already agree to about 1e-8 (5e-9 flow, 1.1e-8
    // pressure), below even the tight tolerance, and both runs may stop there.
    if (rpm < 2000) {
      EXPECT_GT(t.revolutions, r.revolutions) << rpm << " rpm";
    } else {
      EXPECT_GE(t.revolutions, r.revolutions) << rpm << " rpm";
    }
    EXPECT_NEAR(r.delivery_flow_lpm, t.delivery_flow_lpm, 1e-5 * t.delivery_flow_lpm) << rpm << " rpm";
    EXPECT_NEAR(r.delivery_pressure_mean_bar, t.delivery_pressure_mean_bar, 1e-5 * t.delivery_pressure_mean_bar) << rpm;
    EXPECT_NEAR(r.max_chamber_pressure_bar, t.max_chamber_pressure_bar, 3e-5 * t.delivery_pressure_mean_bar) << rpm;
    for (int i = 0; i < 2; ++i)
      EXPECT_NEAR(r.mean_outer_position_um[i], t.mean_outer_position_um[i], 0.001) << rpm << " rpm";  // 1 nm
  }
}

TEST(MicroMotion, TheDynamicPartIsSmallAgainstTheSettledPosition) {
  // The fair baseline of a micro-motion run is the rotor held at its settled position: most of
  // the change against the nominal position is that static offset (issue 16).
  const GeometryModel model(position_table());
  ModelParameters m = operating().model;
  m.micro_motion = true;
  const MicroMotionRun run = solve_micro_motion(model, m, operating().point, operating().options);
  const double against_nominal = run.moving.volumetric_efficiency - run.nominal.volumetric_efficiency;
  const double against_settled = run.moving.volumetric_efficiency - run.settled.volumetric_efficiency;
  EXPECT_GT(std::abs(against_nominal), 5e-3);
  EXPECT_LT(std::abs(against_settled), 0.25 * std::abs(against_nominal));
  // The settled position is where the moving rotor spends the cycle on average.
  const auto& moving = run.moving.mean_outer_position_um;
  const auto& settled = run.settled.mean_outer_position_um;
  EXPECT_GT(std::hypot(settled[0], settled[1]), 5.0);
  EXPECT_LT(std::hypot(moving[0] - settled[0], moving[1] - settled[1]), 0.1 * std::hypot(settled[0], settled[1]));
  // Efficiencies are against the displacement at the rotor's position, which a pump built with
  // the outer rotor displaced there gives independently of the table's interpolation.
  auto c = gerosim::geometry::load_case(std::string(gerosim::test::meshes_dir) + "/g78/g78.toml");
  c.design.placement.outer_offset_mm = {settled[0] * 1e-3, settled[1] * 1e-3};
  const GeometryModel displaced(gerosim::geometry::build_table(gerosim::geometry::Pump(c.design), {180, 0, {}, {}, {}}));
  EXPECT_NEAR(run.settled.displacement_cm3_per_rev, displaced.displacement_m3_per_rev() * 1e6, 2e-4 * run.settled.displacement_cm3_per_rev);
  EXPECT_LT(run.settled.displacement_cm3_per_rev, run.nominal.displacement_cm3_per_rev);
  EXPECT_NEAR(run.settled.volumetric_efficiency,
              run.settled.delivery_flow_lpm / (run.settled.displacement_cm3_per_rev * 1e-3 * operating().point.speed_rpm), 1e-12);
}

TEST(DeliveryLine, EntrainedAirSlowsTheWaveAsTheFluidLawSays) {
  // Korteweg with the chambers' fluid law: c = sqrt(K_eff / rho), 1/K_eff = 1/K(p) + D/(E s).
  // With 1 % air at 1 bar, K(p) of an isothermal air-oil mixture is about 1 / ((1-a)/K_l + a/p)
  // (the air fraction a at p), far below K_l at low pressure and back towards it at high pressure.
  LineParameters l;
  l.length_m = 2, l.diameter_m = 0.01, l.wall_thickness_m = 0.0015, l.wall_modulus_Pa = 210e9;
  FluidProperties oil;
  const DeliveryLine clean(l, oil);
  const double wall = l.diameter_m / (l.wall_modulus_Pa * l.wall_thickness_m);
  EXPECT_NEAR(clean.wave_speed_m_s(), std::sqrt(1 / (1 / oil.bulk_modulus_Pa + wall) / oil.density_kg_m3), 1e-3 * clean.wave_speed_m_s());
  oil.air_fraction = 0.01;
  const DeliveryLine airy(l, oil);
  for (double p : {1e5, 5e5, 20e5}) {
    const double a = 0.01 * (1e5 / p) / (0.99 + 0.01 * 1e5 / p);  // air volume fraction at p (isothermal)
    const double k = 1 / ((1 - a) / oil.bulk_modulus_Pa + a / p);
    const double expected = std::sqrt(1 / (1 / k + wall) / Fluid(oil).density(p));
    EXPECT_NEAR(airy.wave_speed_m_s(p), expected, 0.03 * expected) << p;
  }
  EXPECT_LT(airy.wave_speed_m_s(1e5), 0.3 * clean.wave_speed_m_s());
  EXPECT_GT(airy.wave_speed_m_s(20e5), 2 * airy.wave_speed_m_s(1e5));
}

TEST(Spectrum, ReachesTenPumpHarmonicsOrTheLinesFourthModeAndTheStatedLimit) {
  SolveOptions o = operating().options;
  const Result plain = solve(g78_table(), operating().model, operating().point, o);
  const double pump_hz = 7 * operating().point.speed_rpm / 60;
  EXPECT_NEAR(plain.spectrum_max_hz, 10 * pump_hz, 1e-9);
  ASSERT_FALSE(plain.spectrum.empty());
  EXPECT_LE(plain.spectrum.back().first, plain.spectrum_max_hz + 1e-9);
  EXPECT_GT(plain.spectrum.back().first, plain.spectrum_max_hz - 20);  // the bins are 8/7 x shaft frequency apart
  o.spectrum_max_hz = 400;
  const Result limited = solve(g78_table(), operating().model, operating().point, o);
  EXPECT_LE(limited.spectrum.back().first, 400 + 1e-9);
  // With the line: its modes at 300 rpm are far above 10 pump harmonics (350 Hz).
  const SolverCase c = load_solver_case(std::string(gerosim::test::meshes_dir) + "/g78/g78_ripple.toml");
  OperatingPoint point = c.point;
  point.speed_rpm = 300;
  const Result line = solve(g78_table(), c.model, point, c.options);
  const DeliveryLine pipe(*c.model.line, c.model.fluid);
  const double fourth = 7 * pipe.wave_speed_m_s((1 + line.delivery_pressure_mean_bar) * 1e5) / (4 * c.model.line->length_m);
  EXPECT_NEAR(line.spectrum_max_hz, std::max(10 * 7 * 300 / 60.0, fourth), 0.02 * fourth);
  EXPECT_GT(line.spectrum_max_hz, 350);
}

TEST(DeliveryLineOnThePump, MeanPressureFallsAlongTheLineByHagenPoiseuille) {
  const SolverCase c = load_solver_case(std::string(gerosim::test::meshes_dir) + "/g78/g78_ripple.toml");
  ASSERT_TRUE(c.model.line.has_value());
  ModelParameters m = c.model;
  m.line->sensor_position_m = 0.0;  // at the port
  OperatingPoint point = c.point;
  point.speed_rpm = 500;
  const Result at_port = solve(g78_table(), m, point, c.options);
  m.line->sensor_position_m = m.line->length_m;  // at the orifice
  const Result at_end = solve(g78_table(), m, point, c.options);
  const DeliveryLine line(*m.line, m.fluid);
  const double drop = line.poiseuille_drop_Pa(at_end.delivery_flow_lpm / 60000) / 1e5;
  EXPECT_NEAR(at_port.sensor_pressure_mean_bar - at_end.sensor_pressure_mean_bar, drop, 0.05 * drop + 1e-3);
  EXPECT_LT(std::abs(at_end.mass_balance_error), 1e-4);
  EXPECT_GT(at_end.sensor_ripple_pp_bar, 0.0);
}

TEST(DeliveryLineOnThePump, ItsCycleMeansAreQuietEnoughThatRoundOffDoesNotMoveTheAcceptance) {
  // The line's runs are accepted when two cycle means agree to the steady tolerance (6 Pa at
  // 300 rpm). Were the integration's noise on those means near that, the acceptance would
  // come by chance, and a table that differs in the last digits would take other revolutions
  // (2.71 against 11.9 shaft revolutions before the line's friction states were integrated
  // more tightly). The same table with every face-film column scaled by 1 + 1e-12 must be
  // accepted soon, within one cycle (8/7 shaft revolutions) of the unperturbed run: the
  // integration's noise on a cycle mean is about 3 Pa at 300 rpm (the second cycle's change of
  // the mean delivery pressure came out 8.4e-6 and 1.5e-5 of 5 bar in the two runs, against the
  // tolerance 1e-5), so an acceptance on the edge may move by a cycle, not by ten.
  const SolverCase c = load_solver_case(std::string(gerosim::test::meshes_dir) + "/g78/g78_ripple.toml");
  const auto design = gerosim::geometry::load_case(std::string(gerosim::test::meshes_dir) + "/g78/g78.toml").design;
  gerosim::table::Table table = gerosim::geometry::build_table(gerosim::geometry::Pump(design), {720, 0, {}});
  for (auto& column : table.columns)
    if (column.name.rfind("film_", 0) == 0)
      for (double& v : column.data) v *= 1 + 1e-12;
  const GeometryModel perturbed(std::move(table));
  for (double rpm : {300.0, 400.0, 500.0}) {
    OperatingPoint point = c.point;
    point.speed_rpm = rpm;
    const Result a = solve(g78_table(), c.model, point, c.options), b = solve(perturbed, c.model, point, c.options);
    EXPECT_LE(std::abs(a.revolutions - b.revolutions), 8.0 / 7 + 1e-9) << rpm << " rpm";
    EXPECT_LT(std::max(a.revolutions, b.revolutions), 4.0) << rpm << " rpm";
    EXPECT_NEAR(a.delivery_pressure_mean_bar, b.delivery_pressure_mean_bar, 1e-5 * a.delivery_pressure_mean_bar) << rpm << " rpm";
  }
}

TEST(DeliveryLineOnThePump, StartedBeforeTheCycleItIsAcceptedSoonerAndAgreesWithATighterRun) {
  // G78 at 1000 rpm through the ripple set-up's line starts 17 bar above its periodic mean (the
  // guess assumes the theoretical flow). The pre-roll's Aitken jumps on the pitch means take
  // that off before the first cycle, so that the first two cycles agree; from the guess the
  // first cycle is a transient and the cycle means need 4.57 shaft revolutions. Were the jumps
  // wrong, the same acceptance would simply take longer; a 10 times tighter steady tolerance
  // shows that what is accepted is the periodic state.
  const SolverCase c = load_solver_case(std::string(gerosim::test::meshes_dir) + "/g78/g78_ripple.toml");
  OperatingPoint point = c.point;
  point.speed_rpm = 1000;
  SolveOptions tight = c.options;
  tight.steady_tolerance = 0.1 * c.options.steady_tolerance;
  const Result r = solve(g78_table(), c.model, point, c.options), t = solve(g78_table(), c.model, point, tight);
  EXPECT_LT(r.revolutions, 4.5);  // 3.71 on this table
  EXPECT_NEAR(r.delivery_flow_lpm, t.delivery_flow_lpm, 1e-5 * t.delivery_flow_lpm);
  const double dp_bar = t.delivery_pressure_mean_bar;
  EXPECT_NEAR(r.delivery_pressure_mean_bar, dp_bar, 1e-5 * dp_bar);
  EXPECT_NEAR(r.sensor_pressure_mean_bar, t.sensor_pressure_mean_bar, 1e-5 * dp_bar);
  EXPECT_NEAR(r.sensor_ripple_pp_bar, t.sensor_ripple_pp_bar, 1e-3 * t.sensor_ripple_pp_bar);
}
