#pragma once
// Optimisation studies (docs/study-file.md, [optimisation]): NLopt's derivative-free local
// methods over the parameters' bounds; each evaluation builds the geometry (all cores) and
// solves every point in-process, and is recorded in the study's SQLite database as it finishes.
// A resumed run replays the recorded evaluations (the methods are deterministic), so it asks for
// the same designs and continues where the run stopped.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gerosim/stackup/sample.hpp"
#include "gerosim/stackup/store.hpp"
#include "gerosim/stackup/study.hpp"

namespace gerosim::stackup {

struct OptimisationStep {
  SampleOutcome outcome;
  double objective = 0;     ///< what the optimiser saw (a penalty when infeasible)
  bool feasible = false;    ///< solved, every weighted output finite, no chamber open to both ports
  bool replayed = false;    ///< taken from the database (resume), not computed in this run
};

struct OptimisationResult {
  std::vector<OptimisationStep> history;  ///< evaluation order
  int best = -1;                          ///< index into history of the best feasible step; -1: none
  std::string stop_reason;                ///< NLopt's, in words
};

/// NLopt's derivative-free local method `plan.algorithm` on [lower, upper] from `start`, for at
/// most plan.evaluations calls of `objective`; returns why it stopped. An exception from
/// `objective` stops the run and is rethrown as it was. The methods are deterministic: the same
/// objective values make the same sequence of calls (what resuming relies on).
std::string minimise(const OptimisationPlan& plan, const std::vector<double>& lower, const std::vector<double>& upper,
                     std::vector<double> start, const std::function<double(const std::vector<double>&)>& objective);

/// The objective of an evaluated sample: sum over output columns of weight x value; nullopt
/// when the sample failed, a weighted output is not finite, or a chamber is open to both ports.
std::optional<double> objective_of(const Study& study, const SampleOutcome& outcome);

/// Runs the study's optimisation from its start values. `progress` sees every step as it ends,
/// with the best feasible objective so far (NaN before the first).
OptimisationResult optimise(const Study& study, ResultStore& store,
                            const std::function<void(const OptimisationStep&, double best)>& progress = {});

/// Writes history.csv, optimisation.json, history.svg and, for the best design, best/ (port
/// files and a case using them, when the ports are designed) and before_after.svg (the start
/// and the best design solved at the first point).
void write_optimisation_outputs(const std::filesystem::path& folder, const Study& study, const OptimisationResult& result);

}  // namespace gerosim::stackup
