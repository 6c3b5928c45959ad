// Port plate designer: dead centres against the gerotor's closed form, the designed timing
// against the port overlaps that the table build computes independently (polygon booleans),
// land widths against a direct polygon distance, and the designed G78 plate against the audit's
// findings on the original one.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

#include "gerosim/core/error.hpp"
#include "gerosim/geometry/audit.hpp"
#include "gerosim/geometry/case_file.hpp"
#include "gerosim/geometry/generator.hpp"
#include "gerosim/geometry/port_plate.hpp"
#include "gerosim/geometry/table_build.hpp"
#include "gerosim_test_paths.hpp"

using namespace gerosim::geometry;
namespace fs = std::filesystem;

namespace {

PumpDesign rotors_of(const GerotorParameters& p) {
  const GerotorProfiles rotors = generate_rotors(p);
  GerotorParameters port_p = p;
  port_p.resolution_mm = 2 * p.resolution_mm;
  const PortProfiles ports = generate_ports(port_p, {});
  PumpDesign d{rotors.inner, rotors.outer, ports.suction, ports.delivery, p.inner_teeth, p.width_mm, {}, 0.1};
  d.placement.eccentricity_mm = p.eccentricity_mm;
  return d;
}

double wrapped(double a, double period) {
  a = std::fmod(a, period);
  return a < 0 ? a + period : a;
}

// Angular difference in (-period/2, period/2].
double difference(double a, double b, double period) {
  double d = wrapped(a - b, period);
  return d > period / 2 ? d - period : d;
}

double polygon_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  auto point_segment = [](Vec2 p, Vec2 s0, Vec2 s1) {
    const Vec2 ab = s1 - s0;
    const double t = std::clamp(dot(p - s0, ab) / norm2(ab), 0.0, 1.0);
    return norm(p - (s0 + t * ab));
  };
  double d = 1e300;
  for (const auto& [p, q] : {std::pair{&a, &b}, std::pair{&b, &a}})
    for (Vec2 v : *p)
      for (std::size_t i = 0; i < q->size(); ++i) d = std::min(d, point_segment(v, (*q)[i], (*q)[(i + 1) % q->size()]));
  return d;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("gerosim_port_plate_{}", ::getpid());
  fs::create_directories(dir);
  return dir / name;
}

}  // namespace

// Random admissible Hill gerotors: DC 0 (between outer teeth 0 and 1) is centred at outer-rotor
// angle z_i/z_o theta + 180/z_o deg, so it has its maximum volume at 180 deg and its minimum at
// 360 deg: theta_BDC = (180 - 180/z_o) z_o/z_i, theta_TDC = (360 - 180/z_o) z_o/z_i. The table
// built with the designed plate must show DC 0 trapped exactly over the asked lands.
TEST(PortPlate, TimingOfRandomGerotorsMatchesTheClosedFormAndTheTable) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 3; ++trial) {
    GerotorParameters p;
    p.inner_teeth = 5 + trial;
    p.eccentricity_mm = 1.6 + 0.6 * u(rng);
    p.arc_radius_mm = 5 + 1.5 * u(rng);
    p.arc_centre_radius_mm = 21;
    p.root_radius_mm = 20;
    p.resolution_mm = 0.1;
    try {
      p.check();
    } catch (const gerosim::InputError&) {
      continue;
    }
    const int zo = p.inner_teeth + 1;
    PortTiming t;
    t.land_bdc_deg = 6, t.precompression_deg = 4;
    t.land_tdc_deg = 8, t.predecompression_deg = 3;
    t.min_land_width_mm = 0;
    const PortPlate plate = design_port_plate(rotors_of(p), t);
    const double period = 360.0 * zo / p.inner_teeth;
    SCOPED_TRACE(fmt::format("z_i = {}, e = {:.3f}, r = {:.3f}", p.inner_teeth, p.eccentricity_mm, p.arc_radius_mm));
    EXPECT_NEAR(difference(plate.bdc_deg, (180 - 180.0 / zo) * zo / p.inner_teeth, period), 0, 0.02);
    EXPECT_NEAR(difference(plate.tdc_deg, (360 - 180.0 / zo) * zo / p.inner_teeth, period), 0, 0.02);
    EXPECT_DOUBLE_EQ(plate.land_bdc_deg, 6);
    EXPECT_DOUBLE_EQ(plate.land_tdc_deg, 8);

    PumpDesign designed = rotors_of(p);
    designed.suction = plate.suction, designed.delivery = plate.delivery;
    const int steps = 3600;
    const double step = period / steps;
    const auto table = build_table(Pump(designed), {steps, 0, {}});
    const auto intervals = connection_intervals(table, {});
    int trapped = 0;
    for (const auto& i : intervals) {
      EXPECT_NE(i.state, "both") << "DC " << i.dc << " from " << i.from_deg;
      if (i.dc != 0 || i.state != "trapped") continue;
      ++trapped;
      // The trapped table angles lie strictly inside the designed interval, within one step of its ends.
      const bool at_bdc = std::abs(difference(i.from_deg, plate.suction_closes_deg, period)) < 2 * step;
      const double from = at_bdc ? plate.suction_closes_deg : plate.delivery_closes_deg;
      const double to = at_bdc ? plate.delivery_opens_deg : plate.suction_opens_deg;
      EXPECT_GE(difference(i.from_deg, from, period), -1e-6) << i.from_deg;
      EXPECT_LE(difference(i.from_deg, from, period), step + 1e-6) << i.from_deg;
      EXPECT_LE(difference(i.to_deg, to, period), 1e-6) << i.to_deg;
      EXPECT_GE(difference(i.to_deg, to, period), -step - 1e-6) << i.to_deg;
    }
    EXPECT_EQ(trapped, 2);
  }
}

TEST(PortPlate, NarrowLandsAreWidenedToTheMinimumWidth) {
  GerotorParameters p;
  PortTiming t;
  t.land_tdc_deg = 0, t.predecompression_deg = 0;
  t.land_bdc_deg = 0, t.precompression_deg = 0;
  t.min_land_width_mm = 0;
  const PortPlate sharp = design_port_plate(rotors_of(p), t);
  EXPECT_TRUE(sharp.notes.empty());
  EXPECT_NEAR(polygon_distance(sharp.suction.points, sharp.delivery.points),
              std::min(sharp.land_width_tdc_mm, sharp.land_width_bdc_mm), 1e-6);
  // Ask for 1 mm more than a zero land gives at TDC: the land grows until the material is that wide.
  t.min_land_width_mm = sharp.land_width_tdc_mm + 1;
  const PortPlate plate = design_port_plate(rotors_of(p), t);
  EXPECT_GT(plate.land_tdc_deg, 0.5);
  EXPECT_FALSE(plate.notes.empty());
  EXPECT_NEAR(plate.land_width_tdc_mm, t.min_land_width_mm, 1e-3);
  EXPECT_GE(plate.land_width_bdc_mm, t.min_land_width_mm - 1e-3);
  EXPECT_GE(polygon_distance(plate.suction.points, plate.delivery.points), t.min_land_width_mm - 1e-3);
  // The pre-decompression stays; the delivery port closes earlier.
  EXPECT_NEAR(plate.suction_opens_deg, sharp.suction_opens_deg, 1e-9);
  EXPECT_LT(plate.delivery_closes_deg, sharp.delivery_closes_deg - 0.5);
}

TEST(PortPlate, ImpossibleTimingsAreRefusedNamingTheValue) {
  const PumpDesign d = rotors_of(GerotorParameters{});
  auto message = [&](PortTiming t) {
    try {
      design_port_plate(d, t);
    } catch (const gerosim::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  PortTiming t;
  t.land_tdc_deg = 120;
  EXPECT_NE(message(t).find("'land_tdc_deg' = 120"), std::string::npos) << message(t);
  t = {};
  t.inner_margin_mm = 5;
  EXPECT_NE(message(t).find("margin"), std::string::npos) << message(t);
  t = {};
  t.land_bdc_deg = 90, t.land_tdc_deg = 90, t.predecompression_deg = 90, t.precompression_deg = -90;
  t.min_land_width_mm = 0;
  EXPECT_NE(message(t).find("no shaft angle for a kidney"), std::string::npos) << message(t);
}

// The G78 example's plate traps DC 0 for about 28 deg and cross-connects it for about 12 deg
// (the audit's findings); the designed plate has neither beyond its set lands.
TEST(PortPlate, DesignedG78PlateRemovesTheAuditedTrappingAndCrossPorting) {
  const Case original = load_case(fs::path(gerosim::test::meshes_dir) / "g78" / "g78.toml");
  const auto before = connection_intervals(build_table(Pump(original.design), {1440, 0, {}}), {});
  double longest_trapped = 0, longest_both = 0;
  for (const auto& i : before) {
    if (i.state == "trapped") longest_trapped = std::max(longest_trapped, i.to_deg - i.from_deg);
    if (i.state == "both") longest_both = std::max(longest_both, i.to_deg - i.from_deg);
  }
  EXPECT_GT(longest_trapped, 20);
  EXPECT_GT(longest_both, 5);

  const fs::path case_path = scratch("g78_designed.toml");
  std::ofstream(case_path) << case_with_designed_ports(original, PortTiming{}, case_path.parent_path());
  const Case designed = load_case(case_path);
  ASSERT_TRUE(designed.port_plate.has_value());
  const auto table = build_table(Pump(designed.design), {1440, 0, {}});
  const double step = table.angle.period / 1440;
  for (const auto& i : connection_intervals(table, {})) {
    EXPECT_NE(i.state, "both");
    if (i.state == "trapped") EXPECT_LE(i.to_deg - i.from_deg, PortTiming{}.land_tdc_deg + step) << i.from_deg;
  }
  for (const Finding& f : audit_table(table).findings) EXPECT_NE(f.severity, "error") << f.message;
  fs::remove_all(case_path.parent_path());
}

TEST(PortPlate, CaseFilesDesignTheKidneysAndRefuseBothWays) {
  const fs::path dir = scratch("cases");
  fs::create_directories(dir);
  const fs::path generated = dir / "generated.toml";
  std::ofstream(generated) << "[generator]\ninner_teeth = 7\neccentricity_mm = 2.0\narc_radius_mm = 6.0\n"
                              "arc_centre_radius_mm = 21.0\nroot_radius_mm = 20.0\nwidth_mm = 10.0\n"
                              "land_bdc_deg = 5\nprecompression_deg = 5\n";
  const Case c = load_case(generated);
  ASSERT_TRUE(c.port_plate.has_value());
  EXPECT_DOUBLE_EQ(c.port_plate->land_bdc_deg, 5);
  EXPECT_NEAR(c.port_plate->delivery_opens_deg - c.port_plate->bdc_deg, 5, 1e-9);
  EXPECT_NEAR(c.port_plate->suction_closes_deg, c.port_plate->bdc_deg, 1e-9);

  const fs::path both = dir / "both.toml";
  std::ofstream(both) << fmt::format(
      "[rotors]\ninner_teeth = 7\nwidth_mm = 10\n[rotors.inner]\nfile = '{0}/g78/g78_inner.txt'\n"
      "[rotors.outer]\nfile = '{0}/g78/g78_outer.txt'\n[placement]\neccentricity_mm = 2\n"
      "[ports]\ndesigned = {{ land_tdc_deg = 3 }}\n[ports.suction]\nfile = '{0}/g78/g78_suction.txt'\n",
      gerosim::test::meshes_dir);
  try {
    load_case(both);
    ADD_FAILURE() << "no error";
  } catch (const gerosim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not both"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("both.toml"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
