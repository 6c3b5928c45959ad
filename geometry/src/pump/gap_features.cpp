#include "pump/gap_features.hpp"

#include <algorithm>
#include <cmath>

#include "gerosim/core/roots.hpp"

namespace gerosim::geometry {

double gap_length(const RotorPair& pair, int k, const Seal& s, const Pose& ip, const Pose& op) {
  if (s.gap_mm <= 0) return 0;
  const double target = s.gap_mm * (1 + pair.design.gap_length_factor);
  ToothSearch search(pair, k, ip, op);
  const auto& ws = pair.window_s[k];
  const std::size_t n = pair.window_size[k];
  const std::size_t offset = pair.window_offset(k, s.outer_segment);
  const double s0 = ws[offset] + s.outer_t * (ws[offset + 1] - ws[offset]);
  auto crossing = [&](long dir) {
    double s_prev = s0, d_prev = s.gap_mm;
    for (long i = dir > 0 ? static_cast<long>(offset) + 1 : static_cast<long>(offset); i >= 0 && i < static_cast<long>(n);
         i += dir) {
      const double si = ws[i];
      if ((si - s0) * static_cast<double>(dir) <= 0) continue;  // the vertex at the seal itself
      const double di = search.distance_at(static_cast<std::size_t>(i));
      if (di >= target) {
        // Locate the crossing on the polylines themselves (Illinois regula falsi on the exact
        // distance at interpolated points), not by interpolating between vertex samples.
        const double at = illinois_root([&](double x) { return search.distance_at_s(x) - target; }, s_prev,
                                        d_prev - target, si, di - target, 1e-9 * pair.outer_spacing, 0.0, 40);
        return search.point_at(at);
      }
      s_prev = si, d_prev = di;
    }
    return search.point_at(dir > 0 ? ws[n - 1] : ws[0]);  // gap never opened that far
  };
  return norm(crossing(+1) - crossing(-1));
}

// A steady 1-D Reynolds film passes q = (p_k - p_k+1) / (12 mu I3) + U h_m / 2 (U the sum of the
// wall speeds), so the table stores the conductance 1 / I3 and h_m. The polyline distances are
// shifted by the seal's smooth-minus-polyline gap, so that the film's minimum is h_t. The
// integrands fall off as s^-6 and s^-4 beyond the contact half-width: the cut-off moves 1/I3 by
// < 0.1 % and h_m by < 2 % between 10 h_t and 40 h_t (tests/unit/geometry/test_films.cpp).
std::tuple<double, double, double> gap_film(const RotorPair& pair, int k, const Seal& s, const Pose& ip, const Pose& op) {
  constexpr double film_cutoff = 20;
  const double ht = std::max(s.smooth_gap_mm, 0.0);
  if (!(ht > 0) || s.gap_mm <= 0) return {0.0, 0.0, 0.0};
  const double shift = ht - s.gap_mm;
  ToothSearch search(pair, k, ip, op);
  const auto& ws = pair.window_s[k];
  const std::size_t n = pair.window_size[k];
  const std::size_t offset = pair.window_offset(k, s.outer_segment);
  const double s0 = ws[offset] + s.outer_t * (ws[offset + 1] - ws[offset]);
  double i3 = 0, i2 = 0, i1 = 0;
  auto add = [&](double sa, double ha, double sb, double hb) {  // trapezoid on both integrands
    ha = std::max(ha, ht), hb = std::max(hb, ht);
    const double ds = std::abs(sb - sa);
    i3 += 0.5 * ds * (1 / (ha * ha * ha) + 1 / (hb * hb * hb));
    i2 += 0.5 * ds * (1 / (ha * ha) + 1 / (hb * hb));
    i1 += 0.5 * ds * (1 / ha + 1 / hb);
  };
  for (long dir : {+1L, -1L}) {
    double s_prev = s0, h_prev = ht;
    for (long i = dir > 0 ? static_cast<long>(offset) + 1 : static_cast<long>(offset); i >= 0 && i < static_cast<long>(n);
         i += dir) {
      const double si = ws[static_cast<std::size_t>(i)];
      if ((si - s0) * static_cast<double>(dir) <= 0) continue;
      const double hi = search.distance_at(static_cast<std::size_t>(i)) + shift;
      // Near the seal the film's curvature needs more than the outline's vertices (the
      // queries walk along the outline: each starts from the last one's hit).
      const int parts = std::min(h_prev, hi) < 4 * ht ? 4 : 1;
      double sa = s_prev, ha = h_prev;
      for (int q = 1; q <= parts; ++q) {
        const double sb = s_prev + (si - s_prev) * q / parts;
        const double hb = q == parts ? hi
                                     : pair.signed_distance(ip.inverse(op.apply(search.point_at(sb))), &search.last,
                                                            search.has_last ? &search.last : nullptr) + shift;
        add(sa, ha, sb, hb);
        sa = sb, ha = hb;
      }
      s_prev = si, h_prev = hi;
      if (hi > film_cutoff * ht) break;
    }
  }
  return {1 / i3, i2 / i3, i1};
}

}  // namespace gerosim::geometry
