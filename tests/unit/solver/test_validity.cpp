// The validity notes of a solved point follow what the model and the table give it: each
// left-out term and each failed check has its code, and a run that leaves nothing out of the
// headline numbers has no warning.
#include <gtest/gtest.h>

#include <algorithm>

#include "gerosim/core/error.hpp"
#include "gerosim/geometry/case_file.hpp"
#include "gerosim/geometry/generator.hpp"
#include "gerosim/geometry/pump.hpp"
#include "gerosim/geometry/table_build.hpp"
#include "gerosim/solver/pump_model.hpp"
#include "gerosim/solver/solver_case.hpp"
#include "gerosim_test_paths.hpp"
#include "../geometry/generated_pump.hpp"

using namespace gerosim;

namespace {

const solver::GeometryModel& g78_with_films() {
  static const solver::GeometryModel model = [] {
    const auto c = geometry::load_case(std::string(test::meshes_dir) + "/g78/g78.toml");
    return solver::GeometryModel(geometry::build_table(geometry::Pump(c.design), {360, 0, {}}));
  }();
  return model;
}

const solver::SolverCase& operating() {
  static const solver::SolverCase c = solver::load_solver_case(std::string(test::meshes_dir) + "/g78/g78_operating.toml");
  return c;
}

bool has(const solver::Result& r, const std::string& code, const std::string& severity) {
  return std::any_of(r.validity.begin(), r.validity.end(), [&](const solver::ValidityNote& v) {
    return v.code == code && v.severity == severity && !v.message.empty();
  });
}

int warnings(const solver::Result& r) {
  return static_cast<int>(std::count_if(r.validity.begin(), r.validity.end(), [](const auto& v) { return v.severity == "warning"; }));
}

}  // namespace

TEST(Validity, TheExampleLeavesNothingOutOfItsHeadlineNumbers) {
  const auto r = solver::solve(g78_with_films(), operating().model, operating().point, operating().options);
  EXPECT_EQ(warnings(r), 0);
  EXPECT_TRUE(has(r, "assumed.film_split", "note"));
  EXPECT_TRUE(has(r, "assumed.shaft_seals", "note"));
  EXPECT_TRUE(has(r, "omitted.body_film", "note"));
}

TEST(Validity, EachLeftOutTermHasItsWarning) {
  solver::ModelParameters m = operating().model;
  m.bearing.reset();
  m.lateral = solver::ModelParameters::Lateral::slot;
  m.seal_drag_Nm = 0.01;
  const auto r = solver::solve(g78_with_films(), m, operating().point, operating().options);
  EXPECT_TRUE(has(r, "omitted.journal_bearing", "warning"));
  EXPECT_TRUE(has(r, "assumed.lateral_slot", "note"));
  EXPECT_FALSE(has(r, "assumed.shaft_seals", "note"));
  EXPECT_FALSE(has(r, "assumed.film_split", "note"));
  // A generated table without [faces]: no face drag; no tip leakage asked: said too.
  geometry::GerotorParameters p;
  const solver::GeometryModel bare(geometry::build_table(geometry::Pump(test::generated_design(p)), {360, 0, {}}));
  m.radial_leakage = false;
  const auto b = solver::solve(bare, m, operating().point, operating().options);
  EXPECT_TRUE(has(b, "omitted.face_drag", "warning"));
  EXPECT_TRUE(has(b, "omitted.tip_leakage", "warning"));
}

// A journal in mixed lubrication (G78 in its 20 um clearance at 100 rpm and 10 bar: film
// parameter 2.3) is a warning: its friction rests on the assumed surfaces.
TEST(Validity, AJournalInMixedLubricationIsAWarning) {
  solver::OperatingPoint point = operating().point;
  point.speed_rpm = 100;
  const auto r = solver::solve(g78_with_films(), operating().model, point, operating().options);
  ASSERT_LT(r.bearing_min_film_parameter, 3);
  EXPECT_TRUE(has(r, "check.journal_regime", "warning"));
}

// Below the speed at which the pump's displacement outruns its leakage, fluid flows back from
// the delivery side (G78 at 5 rpm against 10 bar: leakage 0.28 L/min, kinematic flow 0.019): a
// result, with its warning (it was refused, blaming the ports). Ports that really are swapped
// against the rotation are still refused, and now the check says so.
TEST(Validity, BackflowIsAResultAndSwappedPortsAreRefused) {
  solver::OperatingPoint point = operating().point;
  point.speed_rpm = 5;
  const auto r = solver::solve(g78_with_films(), operating().model, point, operating().options);
  EXPECT_LT(r.delivery_flow_lpm, -r.theoretical_flow_lpm);
  EXPECT_TRUE(has(r, "check.backflow", "warning"));
  const auto normal = solver::solve(g78_with_films(), operating().model, operating().point, operating().options);
  EXPECT_FALSE(has(normal, "check.backflow", "warning"));
  // The same table with the two ports' columns exchanged.
  const auto c = geometry::load_case(std::string(test::meshes_dir) + "/g78/g78.toml");
  table::Table t = geometry::build_table(geometry::Pump(c.design), {360, 0, {}});
  for (const auto& [a, b] : {std::pair{"area_suction", "area_delivery"}, std::pair{"dh_suction", "dh_delivery"}}) {
    auto* x = const_cast<table::Column*>(t.find_column(a));
    auto* y = const_cast<table::Column*>(t.find_column(b));
    ASSERT_TRUE(x && y);
    std::swap(x->data, y->data);
  }
  solver::ModelParameters slot = operating().model;
  slot.lateral = solver::ModelParameters::Lateral::slot;  // the films' kidneys are not swapped
  try {
    solver::solve(solver::GeometryModel(t), slot, operating().point, operating().options);
    ADD_FAILURE() << "no error";
  } catch (const gerosim::Error& e) {
    EXPECT_NE(std::string(e.what()).find("the ports open to the chambers against their volume change"), std::string::npos) << e.what();
  }
}

TEST(Validity, APointListsTheChecksItPassedWithTheirFigures) {
  const auto r = solver::solve(g78_with_films(), operating().model, operating().point, operating().options);
  for (const char* code : {"check.periodic", "check.mass_balance", "check.angle_grid", "check.seal_continuity", "check.face_film_roughness"})
    EXPECT_TRUE(has(r, code, "passed")) << code;
}

TEST(Validity, ACoarseAngleGridAndAThinFaceFilmAreWarned) {
  // 16 angles over 411 deg: 25.7 deg steps, coarser than DC 0's port stretches.
  const auto c = geometry::load_case(std::string(test::meshes_dir) + "/g78/g78.toml");
  const solver::GeometryModel coarse(geometry::build_table(geometry::Pump(c.design), {16, 0, {}}));
  const auto coarse_result = solver::solve(coarse, operating().model, operating().point, operating().options);
  EXPECT_TRUE(has(coarse_result, "check.angle_grid", "warning"));
  solver::ModelParameters thin = operating().model;
  thin.film_port_side_m = 2e-6;  // 2.5 roughnesses of 0.8 um
  const auto r = solver::solve(g78_with_films(), thin, operating().point, operating().options);
  EXPECT_TRUE(has(r, "check.face_film_roughness", "warning"));
}
