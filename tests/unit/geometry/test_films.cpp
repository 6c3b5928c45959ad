// Gaps from lubrication theory: the lateral films' finite volumes against closed forms (annulus,
// parallel slot, Petroff drag), their invariants, grid convergence; the tip-gap integrals against
// an independent dense integration on the exact circular-arc gerotor; the solver's use of both.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "gerosim/core/error.hpp"
#include "gerosim/geometry/case_file.hpp"
#include "gerosim/geometry/face_film.hpp"
#include "gerosim/geometry/generator.hpp"
#include "gerosim/geometry/pump.hpp"
#include "gerosim/geometry/table_build.hpp"
#include "gerosim/solver/face_films.hpp"
#include "gerosim/solver/pump_model.hpp"
#include "gerosim_test_paths.hpp"

using namespace gerosim::geometry;
namespace solver = gerosim::solver;

namespace {

constexpr double pi = std::numbers::pi;

std::vector<Vec2> circle(Vec2 c, double r, int n, double from = 0, double to = 2 * pi) {
  std::vector<Vec2> pts;
  const bool closed = to - from >= 2 * pi - 1e-12;
  const int count = closed ? n : n + 1;
  for (int i = 0; i < count; ++i) {
    const double a = from + (to - from) * i / n;
    pts.push_back(c + r * Vec2{std::cos(a), std::sin(a)});
  }
  return pts;
}

// Half of the ring r1 < |x| < r2 above (upper) or below the x axis, counter-clockwise.
std::vector<Vec2> half_ring(double r1, double r2, bool upper, int n) {
  const double from = upper ? 0 : pi, to = upper ? pi : 2 * pi;
  std::vector<Vec2> pts = circle({0, 0}, r2, n, from, to);
  std::vector<Vec2> inner = circle({0, 0}, r1, n, from, to);
  pts.insert(pts.end(), inner.rbegin(), inner.rend());
  return pts;
}

std::vector<Vec2> rectangle(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

// Concentric "rotors": inner disc r2 with bore r1, outer ring from r3 to the rim r4, the gap
// between them two chambers (upper and lower half rings).
FaceLayout annulus(int cells, double inner_speed = 1, double outer_speed = 0.875) {
  FaceLayout L;
  L.inner_outline = circle({0, 0}, 12, 2000);
  L.outer_outline = circle({0, 0}, 14, 2000);
  L.bore_radius_mm = 5, L.rim_radius_mm = 25;
  L.chambers = {half_ring(12, 14, true, 1000), half_ring(12, 14, false, 1000)};
  L.inner_speed = inner_speed, L.outer_speed = outer_speed;
  L.cells_across = cells;
  return L;
}

double drain_conductance(const FaceNetwork& f) {
  const int n = f.regions, drain = n - 1;
  return f.conductance[static_cast<std::size_t>(0 * n + drain)] + f.conductance[static_cast<std::size_t>(1 * n + drain)];
}

}  // namespace

TEST(FaceFilm, ConcentricAnnuliMatchTheirLogarithmicConductance) {
  // Radial flow through an annulus: G = 2 pi / ln(r_out / r_in), per h^3 / 12 mu.
  const double exact = 2 * pi / std::log(12.0 / 5.0) + 2 * pi / std::log(25.0 / 14.0);
  double previous_error = 1;
  for (int cells : {50, 100, 200}) {
    const FaceNetwork f = solve_face_film(annulus(cells));
    const double error = std::abs(drain_conductance(f) / exact - 1);
    EXPECT_LT(error, cells >= 100 ? 0.02 : 0.06) << cells;
    EXPECT_LT(error, previous_error * 0.75) << "no convergence at " << cells << " cells";  // grid convergence
    previous_error = error;
  }
}

TEST(FaceFilm, PetroffDragAndNoCouetteFlowOnConcentricFaces) {
  const FaceNetwork f = solve_face_film(annulus(200));
  // Couette drag factor int r^2 dA over each face: pi / 2 (r_out^4 - r_in^4).
  EXPECT_NEAR(f.drag_inner_mm4 / (pi / 2 * (std::pow(12, 4) - std::pow(5, 4))), 1.0, 0.01);
  EXPECT_NEAR(f.drag_outer_mm4 / (pi / 2 * (std::pow(25, 4) - std::pow(14, 4))), 1.0, 0.01);
  // A rotating concentric face drags no fluid across its circular edges (U . n = 0).
  for (double c : f.couette_mm2) EXPECT_LT(std::abs(c), 1e-3 * 25 * 25) << c;
  // Standing rotors: no Couette flow and no film pressure from motion at all.
  const FaceNetwork still = solve_face_film(annulus(100, 0, 0));
  for (double c : still.couette_mm2) EXPECT_EQ(c, 0.0);
  EXPECT_EQ(still.couette_force_mm4, 0.0);
}

TEST(FaceFilm, ParallelSlotConductanceIsWidthOverLength) {
  // A 6 mm long, 4 mm wide land between two chambers, walled at its sides: G = W / L.
  FaceLayout L;
  L.inner_outline = rectangle(-3, -2, 3, 2);
  L.outer_outline = rectangle(-10, -10, 10, 10);
  L.chambers = {rectangle(-9, -2, -3, 2), rectangle(3, -2, 9, 2)};
  L.bore_radius_mm = 0, L.rim_radius_mm = 25;
  L.inner_speed = L.outer_speed = 0;
  for (int cells : {250, 500}) {  // cell edges on the land's sides (0.2 and 0.1 mm)
    L.cells_across = cells;
    const FaceNetwork f = solve_face_film(L);
    EXPECT_NEAR(f.conductance[0 * 5 + 1], 4.0 / 6.0, 0.01 * 4.0 / 6.0) << cells;
    EXPECT_NEAR(f.conductance[1 * 5 + 0], f.conductance[0 * 5 + 1], 1e-12);
    // The land only: nothing reaches the drain, and the unit-pressure field averages 1/2 over it.
    EXPECT_NEAR(f.conductance[0 * 5 + 4], 0.0, 1e-9);
    EXPECT_NEAR(f.force_mm2[0], 0.5 * 24.0, 0.02 * 12.0);
  }
}

TEST(FaceFilm, NetworkConservesVolumeAndIsSymmetric) {
  // On a real pump face: the pressure-driven network is symmetric with zero row sums by
  // construction (each unit solution's fluxes sum to zero over all regions).
  GerotorParameters p;
  p.resolution_mm = 0.2;
  const GerotorProfiles rotors = generate_rotors(p);
  const PortProfiles ports = generate_ports(p, {});
  PumpDesign d{rotors.inner, rotors.outer, ports.suction, ports.delivery, 7, 10.0, {}, 0.1};
  d.placement.eccentricity_mm = 2.0;
  const Pump pump(d);
  const Snapshot snap = pump.evaluate(13.0);
  FaceLayout L;
  for (Vec2 q : d.inner.points) L.inner_outline.push_back(snap.inner_pose.apply(q));
  for (Vec2 q : d.outer.points) L.outer_outline.push_back(snap.outer_pose.apply(q));
  L.inner_centre = snap.inner_pose.origin, L.outer_centre = snap.outer_pose.origin;
  L.bore_radius_mm = 5, L.rim_radius_mm = 30;
  L.chambers = snap.chamber_polygons;
  L.kidneys = {d.suction.points, d.delivery.points};
  L.outer_speed = 7.0 / 8;
  L.cells_across = 160;
  const FaceNetwork f = solve_face_film(L);
  const int n = f.regions;
  ASSERT_EQ(n, 11);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      EXPECT_GE(f.conductance[static_cast<std::size_t>(a * n + b)], 0.0);
      EXPECT_EQ(f.conductance[static_cast<std::size_t>(a * n + b)], f.conductance[static_cast<std::size_t>(b * n + a)]);
    }
  // Neighbouring chambers are joined through the lands, the kidneys to the chambers over them.
  EXPECT_GT(f.conductance[0 * n + 1], 0.01);
  EXPECT_GT(f.drag_outer_mm4, f.drag_inner_mm4);
}

TEST(TipGap, LubricationIntegralsMatchADenseIntegrationOnTheExactArcGerotor) {
  // The inner profile is the locus P(t) of the arc centres offset inwards by r + c (generator.hpp):
  // sample that curve densely from its closed form, take the gap at a point X of the outer tooth
  // arc as the distance to it, and integrate 1/h^3 and 1/h^2 along the arc (independent of the
  // polylines and of the seal search).
  // Within 2 % at 0.05 mm profiles, 3.5 % at the examples' 0.1 mm (the chords' sagitta shifts
  // the film's shape, not only its minimum).
  for (const auto& [resolution, tolerance] : {std::pair{0.05, 0.02}, std::pair{0.1, 0.035}}) {
  GerotorParameters p;
  p.resolution_mm = resolution;
  const GerotorProfiles rotors = generate_rotors(p);
  const PortProfiles ports = generate_ports(p, {});
  PumpDesign d{rotors.inner, rotors.outer, ports.suction, ports.delivery, 7, 10.0, {}, 0.1};
  d.placement.eccentricity_mm = p.eccentricity_mm;
  const Pump pump(d);
  const int zo = 8;
  for (double shaft_deg : {3.0, 21.0, 40.0}) {
    const Snapshot snap = pump.evaluate(shaft_deg);
    std::vector<Vec2> profile;
    const int dense = 400000;
    for (int i = 0; i < dense; ++i) {
      const double t = 2 * pi * i / dense;
      const Vec2 dp = arc_centre_locus_derivative(p, t);
      const Vec2 outward = Vec2{dp.y, -dp.x} * (1.0 / norm(dp));
      profile.push_back(snap.inner_pose.apply(arc_centre_locus(p, t) - (p.arc_radius_mm + p.tip_clearance_mm) * outward));
    }
    std::size_t hint = 0;
    bool first = true;
    auto gap = [&](Vec2 x) {  // nearest dense point, continued from the previous query
      std::size_t best = hint;
      if (first) {
        for (std::size_t i = 0; i < profile.size(); ++i)
          if (norm2(x - profile[i]) < norm2(x - profile[best])) best = i;
        first = false;
      } else {
        for (long di = -3000; di <= 3000; ++di) {
          const std::size_t i = (hint + profile.size() + static_cast<std::size_t>(di + 3000) - 3000) % profile.size();
          if (norm2(x - profile[i]) < norm2(x - profile[best])) best = i;
        }
      }
      hint = best;
      return norm(x - profile[best]);
    };
    for (int k : {0, 3}) {
      const int tooth = (k + 1) % zo;  // the chamber's leading seal
      const double a0 = snap.outer_pose.angle_rad() + 2 * pi * tooth / zo;
      const Vec2 centre = p.arc_centre_radius_mm * Vec2{std::cos(a0), std::sin(a0)};
      // The arc point nearest the inner rotor, then +-2.5 mm of arc either side (h < 20 h_t).
      const Vec2 seal = snap.seals[static_cast<std::size_t>(tooth)].outer_point;
      const double phi0 = std::atan2(seal.y - centre.y, seal.x - centre.x);
      const double span = 2.5 / p.arc_radius_mm;
      first = true;
      double i3 = 0, i2 = 0, hmin = 1e300;
      std::vector<double> h;
      const int m = 2000;
      for (int i = 0; i <= m; ++i) {
        const double phi = phi0 - span + 2 * span * i / m;
        h.push_back(gap(centre + p.arc_radius_mm * Vec2{std::cos(phi), std::sin(phi)}));
        hmin = std::min(hmin, h.back());
      }
      const double ds = 2 * span * p.arc_radius_mm / m;
      for (int i = 0; i <= m; ++i) {
        if (h[static_cast<std::size_t>(i)] > 20 * hmin) continue;
        const double w = (i == 0 || i == m) ? 0.5 : 1.0;
        i3 += w * ds / std::pow(h[static_cast<std::size_t>(i)], 3), i2 += w * ds / std::pow(h[static_cast<std::size_t>(i)], 2);
      }
      const ChamberFeatures& f = snap.chambers[static_cast<std::size_t>(k)];
      EXPECT_NEAR(f.gap_film_conductance_mm2 * i3, 1.0, tolerance) << resolution << " mm, " << shaft_deg << " deg, DC " << k;
      EXPECT_NEAR(f.gap_mean_height_mm / (i2 / i3), 1.0, tolerance) << resolution << " mm, " << shaft_deg << " deg, DC " << k;
      // Two cylinders at small clearance: h_m -> 4/3 h_t, and the equivalent length h_t^3 I3
      // exceeds the paper's l_t (the span where h < 1.1 h_t).
      EXPECT_GT(f.gap_mean_height_mm / f.gap_height_mm, 1.0);
      EXPECT_LT(f.gap_mean_height_mm / f.gap_height_mm, 1.45);
      EXPECT_GT(std::pow(f.gap_height_mm, 3) / f.gap_film_conductance_mm2, f.gap_length_mm);
    }
  }
}
}

TEST(TipGap, TheCutOffBarelyMovesTheIntegralsOfTwoCylinders) {
  // h = h_t + s^2 / 2R: the integrands fall off as s^-6 and s^-4, so stopping at 10, 20 or 40 h_t
  // changes 1/I3 by < 0.1 % and h_m by < 2 % (the cut-off the table uses is 20 h_t).
  const double ht = 0.03, R = 3.0;
  auto integrals = [&](double cutoff) {
    const double smax = std::sqrt(2 * R * (cutoff - 1) * ht);
    double i3 = 0, i2 = 0;
    const int m = 200000;
    for (int i = 0; i < m; ++i) {
      const double s = -smax + 2 * smax * (i + 0.5) / m, h = ht + s * s / (2 * R), ds = 2 * smax / m;
      i3 += ds / (h * h * h), i2 += ds / (h * h);
    }
    return std::pair{1 / i3, i2 / i3};
  };
  const auto [k20, hm20] = integrals(20);
  for (double cutoff : {10.0, 40.0}) {
    const auto [k, hm] = integrals(cutoff);
    EXPECT_NEAR(k / k20, 1.0, 1e-3) << cutoff;
    EXPECT_NEAR(hm / hm20, 1.0, 0.02) << cutoff;
  }
  // The infinite-film closed forms: I3 = (3 pi / 8) sqrt(2R) h_t^-5/2, h_m = 4/3 h_t.
  const auto [k40, hm40] = integrals(1e4);
  EXPECT_NEAR(k40 * (3 * pi / 8) * std::sqrt(2 * R) * std::pow(ht, -2.5), 1.0, 1e-3);
  EXPECT_NEAR(hm40 / ht, 4.0 / 3.0, 1e-2);
}

namespace {

// A coarse G78 with its faces (bore 5 mm, rim 30 mm), built once.
const gerosim::table::Table& small_g78() {
  static const gerosim::table::Table table = [] {
    GerotorParameters p;
    p.resolution_mm = 0.2;
    const GerotorProfiles rotors = generate_rotors(p);
    GerotorParameters port_p = p;
    port_p.resolution_mm = 0.4;
    const PortProfiles ports = generate_ports(port_p, {});
    PumpDesign d{rotors.inner, rotors.outer, ports.suction, ports.delivery, 7, 10.0, {}, 0.1};
    d.placement.eccentricity_mm = 2.0;
    d.faces = FaceDesign{5.0, 30.0, false, 100, 32};
    return build_table(Pump(d), {360, 0, {}});
  }();
  return table;
}

solver::OperatingPoint point(double rpm, double bar) {
  solver::OperatingPoint op;
  op.speed_rpm = rpm;
  op.delivery_pressure_Pa_abs = (1 + bar) * 1e5;
  return op;
}

}  // namespace

TEST(FaceFilms, NoPressureDifferenceAndNoMotionMeansNoFlowAndNoDrag) {
  const solver::FaceFilms films(small_g78(), 20e-6, 30e-6, 0.02);
  std::vector<double> p(8, 3e5), into(8);
  for (double angle : {0.0, 7.3, 200.0}) {
    const auto f = films.flows(angle, p.data(), 3e5, 3e5, 3e5, 0.0, into.data());
    for (double q : into) EXPECT_NEAR(q, 0.0, 1e-18);
    EXPECT_NEAR(f.suction, 0.0, 1e-18);
    EXPECT_NEAR(f.drain, 0.0, 1e-18);
    const auto l = films.loads(angle, p.data(), 3e5, 3e5, 3e5, 0.0);
    EXPECT_EQ(l.drag_inner_Nm, 0.0);
    EXPECT_EQ(l.drag_outer_Nm, 0.0);
  }
  // Any pressures, no motion: the pressure-driven films conserve volume exactly.
  for (int k = 0; k < 8; ++k) p[static_cast<std::size_t>(k)] = 1e5 * (1 + 3 * k);
  const auto f = films.flows(33.0, p.data(), 1e5, 11e5, 1e5, 0.0, into.data());
  double total = f.suction + f.delivery + f.drain, scale = std::abs(f.suction) + std::abs(f.delivery) + std::abs(f.drain);
  for (double q : into) total += q, scale += std::abs(q);
  EXPECT_LT(std::abs(total), 1e-12 * scale);
  // Poiseuille flows scale with h^3 / mu: the cover film alone at twice the height, 8 times.
  const solver::FaceFilms one(small_g78(), 0, 10e-6, 0.02), two(small_g78(), 0, 20e-6, 0.02);
  std::vector<double> a(8), b(8);
  one.flows(33.0, p.data(), 1e5, 11e5, 1e5, 0.0, a.data());
  two.flows(33.0, p.data(), 1e5, 11e5, 1e5, 0.0, b.data());
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(b[static_cast<std::size_t>(k)], 8 * a[static_cast<std::size_t>(k)], 1e-9 * std::abs(b[static_cast<std::size_t>(k)]) + 1e-20);
}

TEST(GapModels, TheSolverSmoothsTheLubricationColumnsLikeItsBinomialFilter) {
  // small_g78 resampled to 1440 angles (each column periodic-linearly between its own 360), its
  // conductance replaced by c0 (1 + a sin(2 pi j / 4) + b sin(2 pi j / n)): the filter's P passes
  // of (1/4, 1/2, 1/4) damp a wave of k steps by cos^2P(pi / k), exactly, and keep the mean.
  const gerosim::table::Table& coarse = small_g78();
  const std::size_t n0 = coarse.angle.values.size(), n = 4 * n0;
  gerosim::table::Table fine = coarse;
  fine.angle.values.clear();
  for (std::size_t j = 0; j < n; ++j) fine.angle.values.push_back(coarse.angle.period * static_cast<double>(j) / static_cast<double>(n));
  for (gerosim::table::Column& c : fine.columns) {
    const std::vector<double>& from = coarse.column(c.name).data;
    c.data.assign(fine.values_per_column(), 0.0);
    for (std::size_t j = 0; j < n; ++j)
      for (int k = 0; k < fine.chambers; ++k) {
        const double w = static_cast<double>(j % 4) / 4;
        c.data[fine.index(0, j, k)] = (1 - w) * from[coarse.index(0, j / 4, k)] + w * from[coarse.index(0, (j / 4 + 1) % n0, k)];
      }
  }
  const double c0 = 5e-5, a = 0.03, b = 0.5;  // mm2
  auto& conductance = fine.columns[static_cast<std::size_t>(&fine.column("gap_film_conductance") - fine.columns.data())].data;
  for (std::size_t j = 0; j < n; ++j)
    for (int k = 0; k < fine.chambers; ++k)
      conductance[fine.index(0, j, k)] = c0 * (1 + a * std::sin(2 * pi * static_cast<double>(j) / 4) +
                                               b * std::sin(2 * pi * static_cast<double>(j) / static_cast<double>(n) + k));
  const double step = fine.angle.period / static_cast<double>(n);
  const int passes = solver::gap_smoothing_passes(step);
  ASSERT_EQ(passes, 4) << "0.4 deg over steps of " << step << " deg";
  EXPECT_EQ(solver::gap_smoothing_passes(coarse.angle.period / static_cast<double>(n0)), 0) << "coarse tables are read as they are";
  const double short_gain = std::pow(std::cos(pi / 4), 2 * passes), long_gain = std::pow(std::cos(pi / static_cast<double>(n)), 2 * passes);
  const solver::GeometryModel model(fine);
  double worst = 0, mean = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const double smoothed = model.at(2, fine.angle.values[j], 0, 0, solver::GeometryModel::Coefficients::none,
                                     solver::GapForm::lubrication_relative).gap_conductance_m2 * 1e6;
    const double expected = c0 * (1 + a * short_gain * std::sin(2 * pi * static_cast<double>(j) / 4) +
                                  b * long_gain * std::sin(2 * pi * static_cast<double>(j) / static_cast<double>(n) + 2));
    worst = std::max(worst, std::abs(smoothed - expected));
    mean += smoothed / static_cast<double>(n);
  }
  EXPECT_LT(worst, 1e-12 * c0);
  EXPECT_NEAR(mean, c0, 1e-12 * c0);
}

TEST(GapModels, ThePaperModelIgnoresTheNewColumnsExactly) {
  // The paper's tip-gap law and slot: the same numbers on a 1.1-style table without the
  // lubrication and film columns as on the full table.
  gerosim::table::Table old = small_g78();
  std::erase_if(old.columns, [](const gerosim::table::Column& c) {
    return c.name.rfind("film_", 0) == 0 || c.name == "gap_film_conductance" || c.name == "gap_mean_height" ||
           c.name == "gap_shear_integral" || c.name == "contact_rotation_rate" || c.name.rfind("gap_direction", 0) == 0;
  });
  solver::ModelParameters paper;
  paper.gap_form = solver::GapForm::paper_relative;
  paper.lateral = solver::ModelParameters::Lateral::slot;
  const solver::GeometryModel full_model(small_g78()), old_model(old);
  const auto a = solver::solve(full_model, paper, point(1000, 10));
  const auto b = solver::solve(old_model, paper, point(1000, 10));
  EXPECT_EQ(a.delivery_flow_lpm, b.delivery_flow_lpm);
  EXPECT_EQ(a.hydraulic_torque_mean_Nm, b.hydraulic_torque_mean_Nm);
  // The defaults (lubrication gaps, Reynolds films) need the new columns and say so.
  EXPECT_THROW(solver::solve(old_model, solver::ModelParameters{}, point(1000, 10)), gerosim::InputError);
}

TEST(GapModels, LubricationFilmsConserveMassAndFrictionMakesTheShaftTorqueExceedTheIdeal) {
  const solver::GeometryModel model(small_g78());
  solver::ModelParameters m;  // lubrication tip gaps, Reynolds films on both sides
  const auto r = solver::solve(model, m, point(1000, 10));
  EXPECT_LT(std::abs(r.mass_balance_error), 1e-4);
  EXPECT_GT(r.drain_flow_lpm, 0.0);
  EXPECT_GT(r.friction.face_drag_outer_Nm, 0.0);
  EXPECT_GT(r.friction.face_drag_inner_Nm, 0.0);
  EXPECT_GT(r.shaft_torque_Nm, r.hydraulic_torque_mean_Nm);
  EXPECT_GT(r.hydromechanical_efficiency, 0.0);
  EXPECT_LT(r.hydromechanical_efficiency, 1.0);
  EXPECT_NEAR(r.total_efficiency, r.volumetric_efficiency * r.hydromechanical_efficiency, 1e-12);
  // Face drag is Petroff's: proportional to speed at fixed films (mu omega / h).
  const auto fast = solver::solve(model, m, point(2000, 10));
  EXPECT_NEAR(fast.friction.face_drag_outer_Nm / r.friction.face_drag_outer_Nm, 2.0, 1e-9);
  // Thinner films: less leakage, more drag.
  solver::ModelParameters thin = m;
  thin.film_port_side_m = thin.film_cover_side_m = 10e-6;
  const auto t = solver::solve(model, thin, point(1000, 10));
  EXPECT_GT(t.delivery_flow_lpm, r.delivery_flow_lpm);
  EXPECT_NEAR(t.friction.face_drag_outer_Nm / r.friction.face_drag_outer_Nm, 2.0, 1e-9);
}

// The faces' drag is Couette shear of the films, mu omega / h int r^2 dA: it does not depend on
// which law carries the lateral leakage. The paper's slot, or no lateral leakage at all, keep the
// drag of the Reynolds films (the slot used to drop it: eta_hm 0.61 became 0.75 on G78).
TEST(GapModels, FaceDragDoesNotDependOnTheLateralLeakageLaw) {
  const solver::GeometryModel model(small_g78());
  const solver::ModelParameters films;
  solver::ModelParameters slot = films, none = films;
  slot.lateral = solver::ModelParameters::Lateral::slot;
  none.lateral_leakage = false;
  const auto r = solver::solve(model, films, point(1000, 10));
  for (const auto& m : {slot, none}) {
    const auto other = solver::solve(model, m, point(1000, 10));
    EXPECT_NEAR(other.friction.face_drag_outer_Nm, r.friction.face_drag_outer_Nm, 1e-9 * r.friction.face_drag_outer_Nm);
    EXPECT_NEAR(other.friction.face_drag_inner_Nm, r.friction.face_drag_inner_Nm, 1e-9 * r.friction.face_drag_inner_Nm);
    EXPECT_GT(other.shaft_torque_Nm, other.hydraulic_torque_mean_Nm + r.friction.face_drag_outer_Nm);
  }
}

TEST(GapModels, AModelThatTakesOverItsTableSolvesAsOneThatCopiesIt) {
  // The rvalue constructor moves the film columns out of the table instead of copying them; the
  // const one must leave the caller's table whole.
  const gerosim::table::Table& table = small_g78();
  const std::size_t film_values = table.column("film_port_couette").data.size();
  const solver::GeometryModel copied(table);
  const solver::GeometryModel moved{gerosim::table::Table(table)};
  EXPECT_EQ(table.column("film_port_couette").data.size(), film_values);
  const auto a = solver::solve(copied, solver::ModelParameters{}, point(1000, 10));
  const auto b = solver::solve(moved, solver::ModelParameters{}, point(1000, 10));
  EXPECT_GT(a.drain_flow_lpm, 0.0);
  EXPECT_EQ(a.delivery_flow_lpm, b.delivery_flow_lpm);
  EXPECT_EQ(a.drain_flow_lpm, b.drain_flow_lpm);
  EXPECT_EQ(a.friction.face_drag_outer_Nm, b.friction.face_drag_outer_Nm);
}

TEST(EfficiencyMap, SmoothAndTheHydromechanicalEfficiencyRisesWithPressureAsInMeasuredPumps) {
  // Friction barely depends on pressure while the ideal torque grows with it: at fixed speed
  // eta_hm rises with pressure, eta_v falls; at fixed pressure eta_hm falls with speed (drag ~ omega).
  const solver::GeometryModel model(small_g78());
  const solver::ModelParameters m;
  const std::vector<double> speeds = {500, 1000, 2000}, pressures = {2, 5, 10, 20};
  std::vector<std::vector<solver::Result>> grid;
  for (double rpm : speeds) {
    grid.emplace_back();
    for (double bar : pressures) grid.back().push_back(solver::solve(model, m, point(rpm, bar)));
  }
  for (std::size_t i = 0; i < speeds.size(); ++i)
    for (std::size_t j = 1; j < pressures.size(); ++j) {
      EXPECT_GT(grid[i][j].hydromechanical_efficiency, grid[i][j - 1].hydromechanical_efficiency) << speeds[i];
      EXPECT_LT(grid[i][j].volumetric_efficiency, grid[i][j - 1].volumetric_efficiency) << speeds[i];
      EXPECT_NEAR(grid[i][j].total_efficiency, grid[i][j].volumetric_efficiency * grid[i][j].hydromechanical_efficiency, 1e-12);
    }
  for (std::size_t j = 0; j < pressures.size(); ++j)
    for (std::size_t i = 1; i < speeds.size(); ++i)
      EXPECT_LT(grid[i][j].hydromechanical_efficiency, grid[i - 1][j].hydromechanical_efficiency) << pressures[j];
  // Smooth: the shaft torque is nearly affine in pressure at fixed speed (T = T_friction + dp V / 2 pi
  // / eta): second differences small against the first.
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    const auto& row = grid[i];
    const double slope_a = (row[2].shaft_torque_Nm - row[1].shaft_torque_Nm) / 5, slope_b = (row[3].shaft_torque_Nm - row[2].shaft_torque_Nm) / 10;
    EXPECT_NEAR(slope_b / slope_a, 1.0, 0.1) << speeds[i];
  }
}

TEST(Faces, BoreAndRimComeFromTheCadFilesOwnLoops) {
  // G78: a 10 mm bore in the inner STL, a 60 mm ring; ARC67: both parts in one STL, bore 5 mm and
  // rim 30 mm (make_arc67.py), the outer rotor's working outline picked by a point.
  for (const char* name : {"g78/g78.toml", "arc67/arc67.toml"}) {
    const Case c = load_case(std::string(gerosim::test::meshes_dir) + "/" + name);
    ASSERT_TRUE(c.design.faces.has_value()) << name;
    EXPECT_NEAR(c.design.faces->bore_radius_mm, 5.0, 1e-3) << name;
    EXPECT_NEAR(c.design.faces->rim_radius_mm, 30.0, 1e-3) << name;
  }
}

TEST(FaceFilm, AGivenEliminationOrderIsFollowedAndChangesTheNetworkByRoundOffOnly) {
  // The stack-up factorises each sample's films in its nominal design's order. Any order gives
  // the same solution: here the film of an annulus moved by 0.3 mm (cells enter and leave it)
  // in the reverse of the grid's natural order, which AMD would never choose.
  FaceLayout moved = annulus(100);
  for (auto* outline : {&moved.inner_outline, &moved.outer_outline})
    for (Vec2& p : *outline) p.x += 0.3;
  for (auto& c : moved.chambers)
    for (Vec2& p : c) p.x += 0.3;
  moved.inner_centre.x += 0.3;
  const FaceNetwork fresh = solve_face_film(moved);
  const int cells = 102 * 102;
  std::vector<int> reverse(static_cast<std::size_t>(cells));
  for (int c = 0; c < cells; ++c) reverse[static_cast<std::size_t>(c)] = cells - 1 - c;
  moved.elimination_rank = &reverse;
  const FaceNetwork given = solve_face_film(moved);
  // Followed: film cells are eliminated in decreasing cell index.
  int previous_rank = -1, followed = 0;
  for (int c = cells - 1; c >= 0; --c)
    if (const int r = given.elimination_rank[static_cast<std::size_t>(c)]; r >= 0) {
      EXPECT_EQ(r, previous_rank + 1) << "cell " << c;
      previous_rank = r, ++followed;
    }
  EXPECT_EQ(followed, given.film_cells);
  EXPECT_NE(fresh.elimination_rank, given.elimination_rank);
  // Same network.
  ASSERT_EQ(fresh.conductance.size(), given.conductance.size());
  for (std::size_t i = 0; i < fresh.conductance.size(); ++i)
    EXPECT_NEAR(given.conductance[i], fresh.conductance[i], 1e-9 * (1 + std::abs(fresh.conductance[i])));
  for (std::size_t i = 0; i < fresh.force_mm2.size(); ++i) {
    EXPECT_NEAR(given.force_mm2[i], fresh.force_mm2[i], 1e-9 * (1 + std::abs(fresh.force_mm2[i])));
    EXPECT_NEAR(given.couette_mm2[i], fresh.couette_mm2[i], 1e-9 * (1 + std::abs(fresh.couette_mm2[i])));
  }
  EXPECT_NEAR(given.couette_force_mm4, fresh.couette_force_mm4, 1e-9 * (1 + std::abs(fresh.couette_force_mm4)));
}
