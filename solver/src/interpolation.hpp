#pragma once
// Interpolation weights shared by the geometry model (over the position grid) and the journal
// bearing's table (over the eccentricity ratio).
#include <algorithm>
#include <vector>

namespace gerosim::solver {

// Catmull-Rom weights on a non-uniform axis (one-sided slopes at its ends), for the cell
// holding x (clamped to the axis): weights of value and derivative on nodes first .. first+3.
struct AxisWeights {
  int first = 0;
  double w[4] = {0, 0, 0, 0}, dw[4] = {0, 0, 0, 0};
};
inline AxisWeights axis_weights(const std::vector<double>& axis, double x) {
  AxisWeights a;
  const int n = static_cast<int>(axis.size());
  int i = static_cast<int>(std::upper_bound(axis.begin(), axis.end(), x) - axis.begin()) - 1;
  i = std::clamp(i, 0, n - 2);
  const double h = axis[i + 1] - axis[i], s = std::clamp((x - axis[i]) / h, 0.0, 1.0);
  const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s, h01 = 1 - h00, h11 = s * s * s - s * s;
  const double d00 = (6 * s * s - 6 * s) / h, d10 = (3 * s * s - 4 * s + 1) / h, d01 = -d00, d11 = (3 * s * s - 2 * s) / h;
  a.first = i - 1;
  auto add = [&](int node, double value, double derivative) { a.w[node - a.first] += value, a.dw[node - a.first] += derivative; };
  add(i, h00, d00), add(i + 1, h01, d01);
  auto slope = [&](int node, double value, double derivative) {
    const int lo = std::max(node - 1, 0), hi = std::min(node + 1, n - 1);
    const double span = axis[hi] - axis[lo];
    add(hi, value / span, derivative / span), add(lo, -value / span, -derivative / span);
  };
  slope(i, h * h10, h * d10), slope(i + 1, h * h11, h * d11);
  return a;
}

}  // namespace gerosim::solver
