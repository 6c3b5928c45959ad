#pragma once
// Statistics of a study's outputs and the sensitivities of each output to each parameter.
#include <optional>
#include <string>
#include <vector>

namespace gerosim::stackup {

struct OutputStatistics {
  std::string name;
  int count = 0;              ///< samples with a value
  double mean = 0, sd = 0, min = 0, max = 0;
  double p01 = 0, p05 = 0, p50 = 0, p95 = 0, p99 = 0;  ///< percentiles (linear interpolation)
  std::optional<double> lower, upper;                    ///< spec limits
  double out_of_spec_fraction = 0;  ///< of the samples with a value
  std::optional<double> cpk;        ///< min(USL - mean, mean - LSL) / (3 sd); none without limits or spread
};

/// Statistics of values (non-finite ones are skipped) against optional spec limits.
OutputStatistics describe(const std::string& name, const std::vector<double>& values,
                          std::optional<double> lower, std::optional<double> upper);

/// Spearman rank correlation (average ranks for ties); NaN if either side has no spread.
double rank_correlation(const std::vector<double>& x, const std::vector<double>& y);

/// Standardised regression coefficients of y on the columns of x (x[j] is parameter j over the
/// samples): the least-squares slopes of the standardised variables. NaN for a parameter
/// without spread; all NaN if there are too few samples (<= parameters + 1).
/// `r_squared`, if given, receives the linear model's coefficient of determination (NaN when
/// there is no fit): how much of the output's spread the coefficients explain.
std::vector<double> standardised_regression(const std::vector<std::vector<double>>& x,
                                            const std::vector<double>& y, double* r_squared = nullptr);

}  // namespace gerosim::stackup
