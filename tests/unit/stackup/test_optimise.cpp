// Optimisation: NLopt's methods on smooth objectives with known optima, their determinism (which
// resuming relies on), exceptions passed through, study-file errors, and a small G78 port-timing
// optimisation that is interrupted, resumed, and ends exactly as an uninterrupted run.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "gerosim/core/error.hpp"
#include "gerosim/stackup/optimise.hpp"
#include "gerosim_test_paths.hpp"

namespace fs = std::filesystem;
using namespace gerosim::stackup;

namespace {

fs::path temp_folder(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / fmt::format("gerosim_optimise_{}_{}", name, ::getpid());
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

OptimisationPlan plan(const std::string& algorithm, int evaluations, double tolerance = 1e-8) {
  OptimisationPlan p;
  p.algorithm = algorithm, p.evaluations = evaluations, p.relative_tolerance = tolerance;
  return p;
}

// A port-timing study of the designed G78 on a coarse grid (fast), `evaluations` long.
fs::path write_study(const fs::path& folder, int evaluations, const std::string& extra = "") {
  const fs::path study = folder / "study.toml";
  std::ofstream(study) << fmt::format(R"(case = "{0}/g78/g78_designed.toml"
operating = "{0}/g78/g78_operating.toml"
[optimisation]
evaluations = {1}
angle_steps = 96
[[points]]
speed_rpm = 1000.0
delivery_pressure_bar = 10.0
[[parameters]]
name = "ports.land_tdc_deg"
lower = 0.0
upper = 8.0
start = 6.0
[[parameters]]
name = "ports.predecompression_deg"
lower = -2.0
upper = 6.0
[[outputs]]
name = "max_chamber_pressure_bar"
weight = 1.0
{2})",
                                      gerosim::test::meshes_dir, evaluations, extra);
  return study;
}

}  // namespace

TEST(Minimise, FindsTheKnownOptimumOfSmoothObjectives) {
  for (const char* algorithm : {"bobyqa", "cobyla", "neldermead", "sbplx"}) {
    SCOPED_TRACE(algorithm);
    // A shifted, scaled quadratic bowl with its minimum inside the bounds ...
    std::vector<double> best;
    double best_f = INFINITY;
    auto bowl = [&](const std::vector<double>& x) {
      const double f = std::pow(x[0] - 1.5, 2) + 10 * std::pow(x[1] + 0.5, 2) + 0.1 * std::pow(x[2] - 3, 2);
      if (f < best_f) best_f = f, best = x;
      return f;
    };
    minimise(plan(algorithm, 2000), {-5, -5, -5}, {5, 5, 5}, {0, 0, 0}, bowl);
    EXPECT_NEAR(best[0], 1.5, 1e-3);
    EXPECT_NEAR(best[1], -0.5, 1e-3);
    EXPECT_NEAR(best[2], 3.0, 1e-2);
    // ... and with it beyond an upper bound: the optimum is on the bound.
    best_f = INFINITY;
    minimise(plan(algorithm, 2000), {-5, -5, -5}, {1, 5, 5}, {0, 0, 0}, bowl);
    EXPECT_NEAR(best[0], 1.0, 1e-3);
    EXPECT_NEAR(best[1], -0.5, 1e-3);
  }
  // Rosenbrock's valley, minimum at (1, 1).
  std::vector<double> best;
  double best_f = INFINITY;
  minimise(plan("bobyqa", 3000), {-2, -2}, {2, 2}, {-1.2, 1}, [&](const std::vector<double>& x) {
    const double f = 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2);
    if (f < best_f) best_f = f, best = x;
    return f;
  });
  EXPECT_NEAR(best[0], 1, 1e-3);
  EXPECT_NEAR(best[1], 1, 2e-3);
}

TEST(Minimise, StartsAtTheStartAndRepeatsItsCallsExactly) {
  auto record = [](std::vector<std::vector<double>>& calls) {
    return [&calls](const std::vector<double>& x) {
      calls.push_back(x);
      return std::pow(x[0] - 0.3, 2) + std::pow(x[1] - 0.7, 4) + std::sin(3 * x[0]);
    };
  };
  std::vector<std::vector<double>> first, second;
  // The start lies closer to the lower bound than a quarter of the range: BOBYQA must not move it.
  minimise(plan("bobyqa", 40), {-2, 0}, {8, 1}, {-1.5, 0.5}, record(first));
  minimise(plan("bobyqa", 40), {-2, 0}, {8, 1}, {-1.5, 0.5}, record(second));
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first.front(), (std::vector<double>{-1.5, 0.5}));
  EXPECT_EQ(first, second);  // bit for bit
}

TEST(Minimise, PassesTheObjectivesExceptionThrough) {
  int calls = 0;
  try {
    minimise(plan("bobyqa", 50), {0, 0}, {1, 1}, {0.5, 0.5}, [&](const std::vector<double>& x) {
      if (++calls == 3) throw gerosim::InputError("objective refused the design");
      return x[0] + x[1];
    });
    ADD_FAILURE() << "no exception";
  } catch (const gerosim::InputError& e) {
    EXPECT_STREQ(e.what(), "objective refused the design");
  }
  EXPECT_EQ(calls, 3);
}

TEST(OptimisationStudy, ErrorsNameTheKeyAndWhatIsExpected) {
  const fs::path dir = temp_folder("errors");
  auto message = [&](const std::string& study_text) {
    const fs::path p = dir / "bad.toml";
    std::ofstream(p) << study_text;
    try {
      load_study(p);
    } catch (const gerosim::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string head = fmt::format("case = \"{0}/g78/g78.toml\"\noperating = \"{0}/g78/g78_operating.toml\"\n",
                                       gerosim::test::meshes_dir);
  const std::string designed = fmt::format("case = \"{0}/g78/g78_designed.toml\"\noperating = \"{0}/g78/g78_operating.toml\"\n",
                                           gerosim::test::meshes_dir);
  const std::string parameter = "[[parameters]]\nname = \"ports.land_bdc_deg\"\nlower = 0\nupper = 5\n";
  const std::string objective = "[[outputs]]\nname = \"max_chamber_pressure_bar\"\nweight = 1\n";
  std::string m = message(head + "[optimisation]\n" + parameter + objective);
  EXPECT_NE(m.find("needs a base case whose kidneys are designed"), std::string::npos) << m;
  m = message(designed + "[optimisation]\n" + parameter + "[[outputs]]\nname = \"max_chamber_pressure_bar\"\n");
  EXPECT_NE(m.find("non-zero weight"), std::string::npos) << m;
  m = message(designed + "[optimisation]\nalgorithm = \"cmaes\"\n" + parameter + objective);
  EXPECT_NE(m.find("'cmaes' is not known"), std::string::npos) << m;
  m = message(designed + "[optimisation]\n[[parameters]]\nname = \"ports.land_bdc_deg\"\nlower = 3\nupper = 5\n" + objective);
  EXPECT_NE(m.find("start value 2"), std::string::npos) << m;
  m = message(designed + "[optimisation]\n[sampling]\nmethod = \"monte_carlo\"\nsamples = 2\n" + parameter + objective);
  EXPECT_NE(m.find("one of them"), std::string::npos) << m;
}

// An interrupted optimisation resumes by replaying what the database holds and then continues:
// it ends with exactly the history of a run that was never interrupted.
TEST(OptimisationStudy, AnInterruptedRunResumesToTheUninterruptedResult) {
  const fs::path dir = temp_folder("resume");
  const Study study = load_study(write_study(dir, 6));
  OptimisationResult whole;
  {
    ResultStore store(dir / "whole.sqlite", study, ResultStore::Mode::create);
    whole = optimise(study, store);
  }
  ASSERT_EQ(whole.history.size(), 6u);
  ASSERT_GE(whole.best, 0);
  EXPECT_EQ(whole.history.front().outcome.inputs, (std::vector<double>{6.0, 1.0}));  // the start: case's predecompression
  for (const auto& step : whole.history) EXPECT_TRUE(step.feasible) << step.outcome.reason;

  {
    ResultStore store(dir / "broken.sqlite", study, ResultStore::Mode::create);
    int seen = 0;
    EXPECT_THROW(optimise(study, store,
                          [&](const OptimisationStep&, double) {
                            if (++seen == 3) throw gerosim::IoError("killed");
                          }),
                 gerosim::IoError);
  }
  ResultStore store(dir / "broken.sqlite", study, ResultStore::Mode::resume);
  EXPECT_EQ(store.finished().size(), 3u);
  const OptimisationResult resumed = optimise(study, store);
  ASSERT_EQ(resumed.history.size(), whole.history.size());
  for (std::size_t i = 0; i < whole.history.size(); ++i) {
    EXPECT_EQ(resumed.history[i].replayed, i < 3) << i;
    EXPECT_EQ(resumed.history[i].outcome.inputs, whole.history[i].outcome.inputs) << i;
    EXPECT_EQ(resumed.history[i].objective, whole.history[i].objective) << i;
  }
  EXPECT_EQ(resumed.best, whole.best);

  // The outputs: the history, the best plate's files and a case using them, which loads.
  write_optimisation_outputs(dir / "out", study, resumed);
  for (const char* f : {"history.csv", "optimisation.json", "history.svg", "before_after.svg", "best/suction.txt",
                        "best/delivery.dxf", "best/g78_designed_best.toml"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  const gerosim::geometry::Case best = gerosim::geometry::load_case(dir / "out" / "best" / "g78_designed_best.toml");
  ASSERT_TRUE(best.port_plate.has_value());
  EXPECT_DOUBLE_EQ(best.port_plate->timing.land_tdc_deg, resumed.history[static_cast<std::size_t>(resumed.best)].outcome.inputs[0]);
  fs::remove_all(dir);
}
