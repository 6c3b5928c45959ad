#pragma once
// Outputs of a study, all written atomically into one folder (docs/cli-gerosim-stackup.md):
// results.csv and results.json (one row per sample: inputs, status, outputs, reason),
// summary.json (statistics per output, sensitivities per parameter and output), and the plots
// histograms.svg, tornado.svg and scatter.svg. Nothing here depends on timings, so a resumed
// or a parallel run writes the same bytes as an uninterrupted serial one.
#include <filesystem>
#include <string>
#include <vector>

#include "gerosim/stackup/analysis.hpp"
#include "gerosim/stackup/sample.hpp"
#include "gerosim/stackup/study.hpp"

namespace gerosim::stackup {

struct Sensitivity {
  std::string parameter, output;
  double rank_correlation = 0;  ///< Spearman (Monte Carlo, Latin hypercube)
  double src = 0;               ///< standardised regression coefficient (Monte Carlo, Latin hypercube)
  double low = 0, high = 0;     ///< one-at-a-time: the output at the parameter's low and high limit
  double swing = 0;             ///< one-at-a-time: high - low
};

struct StudySummary {
  int samples = 0, ok = 0, invalid_geometry = 0, failed = 0;
  std::vector<OutputStatistics> outputs;  ///< Study::output_columns() order
  std::vector<double> r_squared;           ///< per output: the linear model's R² (NaN for one-at-a-time)
  std::vector<Sensitivity> sensitivities; ///< per output, per parameter
};

StudySummary summarise(const Study& study, const std::vector<SampleOutcome>& outcomes);

/// Writes results.csv, results.json, summary.json and the plots into `folder`.
void write_study_outputs(const std::filesystem::path& folder, const Study& study,
                         const std::vector<SampleOutcome>& outcomes);

}  // namespace gerosim::stackup
