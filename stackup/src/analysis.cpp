#include "gerosim/stackup/analysis.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace gerosim::stackup {

namespace {

const double nan = std::numeric_limits<double>::quiet_NaN();

// Percentile by linear interpolation between order statistics (Hyndman-Fan type 7, the
// default of R and NumPy).
double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return nan;
  const double h = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// Ranks 1..n, ties get the average of the ranks they span.
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double average = 0.5 * static_cast<double>(i + j) + 1;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = average;
    i = j + 1;
  }
  return r;
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n, my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  // Spread below round-off of the mean is no spread.
  const double tiny = 1e-24 * n;
  if (sxx <= tiny * (mx * mx + 1e-300) || syy <= tiny * (my * my + 1e-300)) return nan;
  return sxy / std::sqrt(sxx * syy);
}

}  // namespace

OutputStatistics describe(const std::string& name, const std::vector<double>& values, std::optional<double> lower,
                          std::optional<double> upper) {
  OutputStatistics s;
  s.name = name, s.lower = lower, s.upper = upper;
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  std::sort(v.begin(), v.end());
  s.count = static_cast<int>(v.size());
  if (v.empty()) {
    s.mean = s.sd = s.min = s.max = s.p01 = s.p05 = s.p50 = s.p95 = s.p99 = nan;
    return s;
  }
  const double n = static_cast<double>(v.size());
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / n;
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / (n - 1)) : 0;  // sample standard deviation
  s.min = v.front(), s.max = v.back();
  s.p01 = percentile(v, 0.01), s.p05 = percentile(v, 0.05), s.p50 = percentile(v, 0.5);
  s.p95 = percentile(v, 0.95), s.p99 = percentile(v, 0.99);
  int out = 0;
  for (double x : v) out += (lower && x < *lower) || (upper && x > *upper);
  s.out_of_spec_fraction = out / n;
  if ((lower || upper) && s.sd > 0) {
    double cpk = std::numeric_limits<double>::infinity();
    if (upper) cpk = std::min(cpk, (*upper - s.mean) / (3 * s.sd));
    if (lower) cpk = std::min(cpk, (s.mean - *lower) / (3 * s.sd));
    s.cpk = cpk;
  }
  return s;
}

double rank_correlation(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> fx, fy;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i])) fx.push_back(x[i]), fy.push_back(y[i]);
  if (fx.size() < 3) return nan;
  return pearson(ranks(fx), ranks(fy));
}

std::vector<double> standardised_regression(const std::vector<std::vector<double>>& x, const std::vector<double>& y,
                                            double* r_squared) {
  if (r_squared) *r_squared = nan;
  const std::size_t p = x.size();
  std::vector<double> src(p, nan);
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < y.size(); ++i) {
    bool finite = std::isfinite(y[i]);
    for (const auto& column : x) finite = finite && std::isfinite(column[i]);
    if (finite) rows.push_back(i);
  }
  auto standardise = [&](const std::vector<double>& v, Eigen::VectorXd& out) {
    out.resize(static_cast<Eigen::Index>(rows.size()));
    for (std::size_t r = 0; r < rows.size(); ++r) out[static_cast<Eigen::Index>(r)] = v[rows[r]];
    const double mean = out.mean();
    out.array() -= mean;
    const double sd = std::sqrt(out.squaredNorm() / std::max<double>(1, static_cast<double>(rows.size()) - 1));
    if (!(sd > 1e-12 * (std::abs(mean) + 1e-300))) return false;
    out /= sd;
    return true;
  };
  Eigen::VectorXd ys;
  if (!standardise(y, ys)) return src;
  std::vector<std::size_t> active;
  Eigen::MatrixXd a(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(p));
  for (std::size_t j = 0; j < p; ++j) {
    Eigen::VectorXd column;
    if (standardise(x[j], column)) a.col(static_cast<Eigen::Index>(active.size())) = column, active.push_back(j);
  }
  if (rows.size() <= active.size() + 1) return src;
  const Eigen::VectorXd beta =
      a.leftCols(static_cast<Eigen::Index>(active.size())).colPivHouseholderQr().solve(ys);
  for (std::size_t k = 0; k < active.size(); ++k) src[active[k]] = beta[static_cast<Eigen::Index>(k)];
  if (r_squared) {
    const Eigen::VectorXd residual = ys - a.leftCols(static_cast<Eigen::Index>(active.size())) * beta;
    *r_squared = 1 - residual.squaredNorm() / ys.squaredNorm();
  }
  return src;
}

}  // namespace gerosim::stackup
