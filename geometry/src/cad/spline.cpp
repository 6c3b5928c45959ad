#include "cad/spline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "gerosim/core/error.hpp"

namespace gerosim::geometry {

namespace {

struct Homogeneous {
  double x, y, w;
};

// De Boor's algorithm on homogeneous control points: the point at u in knot span k
// (knots[k] <= u <= knots[k + 1]), degree p.
Vec2 de_boor(const std::vector<double>& t, const std::vector<Homogeneous>& points, int p, std::size_t k, double u) {
  std::vector<Homogeneous> d(static_cast<std::size_t>(p) + 1);
  for (int j = 0; j <= p; ++j) d[j] = points[k - p + j];
  for (int r = 1; r <= p; ++r)
    for (int j = p; j >= r; --j) {
      const double lo = t[k - p + j], hi = t[k + 1 + j - r];
      const double alpha = hi > lo ? (u - lo) / (hi - lo) : 0.0;
      d[j] = {(1 - alpha) * d[j - 1].x + alpha * d[j].x, (1 - alpha) * d[j - 1].y + alpha * d[j].y,
              (1 - alpha) * d[j - 1].w + alpha * d[j].w};
    }
  return {d[p].x / d[p].w, d[p].y / d[p].w};
}

std::size_t take(std::size_t wanted, std::size_t& budget, const std::string& where) {
  if (wanted > budget)
    throw InputError(fmt::format("{}: tessellating the SPLINE needs more than the {} points left of the point "
                                 "budget (docs/case-file.md): the curve is far larger than the resolution",
                                 where, budget));
  budget -= wanted;
  return wanted;
}

// Segments for a length: at least `minimum`, about one per resolution, checked before any
// conversion to an integer (a huge length must not overflow).
std::size_t segments_for(double length, double resolution, std::size_t minimum, std::size_t budget,
                         const std::string& where) {
  const double wanted = std::ceil(length / resolution);
  if (!(wanted <= static_cast<double>(budget)))
    throw InputError(fmt::format("{}: tessellating the SPLINE at {} needs {:.3g} points, more than the {} left "
                                 "of the point budget (docs/case-file.md)",
                                 where, resolution, wanted, budget));
  return std::max(minimum, static_cast<std::size_t>(wanted));
}

// Natural cubic through the fit points, chord-length parameter: per coordinate, the second
// derivatives from the tridiagonal system (Thomas algorithm).
std::vector<Vec2> fit_curve(const std::vector<Vec2>& q, double resolution, std::size_t& budget,
                            const std::string& where) {
  const std::size_t n = q.size();
  std::vector<double> h(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = norm(q[i + 1] - q[i]);
    if (!(h[i] > 0)) throw InputError(fmt::format("{}: SPLINE fit points {} and {} coincide", where, i, i + 1));
  }
  auto second_derivatives = [&](auto coordinate) {
    std::vector<double> m(n, 0.0);
    if (n < 3) return m;
    std::vector<double> c(n, 0.0), r(n, 0.0);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double a = h[i - 1], b = 2 * (h[i - 1] + h[i]), cc = h[i];
      const double rhs = 6 * ((coordinate(q[i + 1]) - coordinate(q[i])) / h[i] - (coordinate(q[i]) - coordinate(q[i - 1])) / h[i - 1]);
      const double denom = b - a * c[i - 1];
      c[i] = cc / denom;
      r[i] = (rhs - a * r[i - 1]) / denom;
    }
    for (std::size_t i = n - 2; i >= 1; --i) m[i] = r[i] - c[i] * m[i + 1];
    return m;
  };
  const auto mx = second_derivatives([](Vec2 p) { return p.x; });
  const auto my = second_derivatives([](Vec2 p) { return p.y; });
  std::vector<Vec2> out{q[0]};
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const std::size_t steps = take(segments_for(h[i], resolution, 2, budget, where), budget, where);
    for (std::size_t s = 1; s <= steps; ++s) {
      const double u = h[i] * static_cast<double>(s) / static_cast<double>(steps), v = h[i] - u;
      auto eval = [&](double a, double b, double ma, double mb) {
        return (ma * v * v * v + mb * u * u * u) / (6 * h[i]) + (a / h[i] - ma * h[i] / 6) * v + (b / h[i] - mb * h[i] / 6) * u;
      };
      out.push_back(s == steps ? q[i + 1] : Vec2{eval(q[i].x, q[i + 1].x, mx[i], mx[i + 1]), eval(q[i].y, q[i + 1].y, my[i], my[i + 1])});
    }
  }
  return out;
}

}  // namespace

std::vector<Vec2> tessellate_spline(const SplineInput& s, double resolution, std::size_t& budget,
                                    const std::string& where) {
  auto finite = [](Vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); };
  for (Vec2 p : s.control_points)
    if (!finite(p)) throw InputError(fmt::format("{}: a SPLINE control point is not finite", where));
  for (Vec2 p : s.fit_points)
    if (!finite(p)) throw InputError(fmt::format("{}: a SPLINE fit point is not finite", where));
  if (s.control_points.empty()) {
    if (s.fit_points.size() < 2)
      throw InputError(fmt::format("{}: a SPLINE has neither control points nor two fit points", where));
    return fit_curve(s.fit_points, resolution, budget, where);
  }
  const int p = s.degree;
  const std::size_t n = s.control_points.size();
  if (p < 1 || p > 11) throw InputError(fmt::format("{}: SPLINE degree {} is not 1..11", where, p));
  if (n < static_cast<std::size_t>(p) + 1)
    throw InputError(fmt::format("{}: a degree-{} SPLINE needs at least {} control points, it has {}", where, p, p + 1, n));
  if (s.knots.size() != n + p + 1)
    throw InputError(fmt::format("{}: a degree-{} SPLINE with {} control points needs {} knots, it has {}", where, p,
                                 n, n + p + 1, s.knots.size()));
  for (std::size_t i = 0; i < s.knots.size(); ++i) {
    if (!std::isfinite(s.knots[i])) throw InputError(fmt::format("{}: SPLINE knot {} is not finite", where, i));
    if (i > 0 && s.knots[i] < s.knots[i - 1])
      throw InputError(fmt::format("{}: SPLINE knots decrease at knot {} ({} after {})", where, i, s.knots[i], s.knots[i - 1]));
  }
  if (!s.weights.empty() && s.weights.size() != n)
    throw InputError(fmt::format("{}: SPLINE has {} weights for {} control points", where, s.weights.size(), n));
  // Only the weights' ratios shape the curve: scaled by the largest, a weight of 1e308 cannot
  // overflow the homogeneous points into NaN.
  double largest = 0;
  for (std::size_t i = 0; i < s.weights.size(); ++i) {
    const double w = s.weights[i];
    if (!(w > 0 && std::isfinite(w))) throw InputError(fmt::format("{}: SPLINE weight {} = {} must be > 0", where, i, w));
    largest = std::max(largest, w);
  }
  std::vector<Homogeneous> points(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = s.weights.empty() ? 1.0 : s.weights[i] / largest;
    if (!(w >= 1e-12))
      throw InputError(fmt::format("{}: SPLINE weight {} = {} is below 1e-12 of the largest ({}): expected weights of "
                                   "comparable size",
                                   where, i, s.weights[i], largest));
    points[i] = {w * s.control_points[i].x, w * s.control_points[i].y, w};
  }
  std::vector<Vec2> out;
  const auto& t = s.knots;
  for (std::size_t k = static_cast<std::size_t>(p); k < n; ++k) {
    if (!(t[k + 1] > t[k])) continue;  // empty span (repeated knot)
    double length = 0;  // of the control points that shape this span
    for (std::size_t j = k - p; j < k; ++j) length += norm(s.control_points[j + 1] - s.control_points[j]);
    const std::size_t steps = take(segments_for(length, resolution, 4, budget, where), budget, where);
    if (out.empty()) out.push_back(de_boor(t, points, p, k, t[k]));
    for (std::size_t i = 1; i <= steps; ++i)
      out.push_back(de_boor(t, points, p, k, t[k] + (t[k + 1] - t[k]) * static_cast<double>(i) / static_cast<double>(steps)));
  }
  if (out.size() < 2) throw InputError(fmt::format("{}: the SPLINE's knots span no interval", where));
  return out;
}

}  // namespace gerosim::geometry
