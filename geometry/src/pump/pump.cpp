#include "gerosim/geometry/pump.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <tuple>

#include "outline/closest_point.hpp"
#include "outline/exact.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/core/roots.hpp"

namespace gerosim::geometry {

namespace {
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

Vec2 unit(Vec2 v) {
  const double n = norm(v);
  return n > 0 ? v * (1.0 / n) : Vec2{};
}
// Circle through three points (centre, radius); nullopt when they are (nearly) collinear.
std::optional<std::pair<Vec2, double>> circle_through(Vec2 a, Vec2 b, Vec2 c) {
  const Vec2 ab = b - a, ac = c - a;
  const double d = 2 * cross(ab, ac);
  if (!(std::abs(d) > 1e-12 * norm(ab) * norm(ac))) return std::nullopt;
  const Vec2 centre = a + Vec2{(ac.y * norm2(ab) - ab.y * norm2(ac)) / d, (ab.x * norm2(ac) - ac.x * norm2(ab)) / d};
  return std::make_pair(centre, norm(a - centre));
}

double wrap_angle(double a) {  // to [-pi, pi)
  return a - 2 * pi * std::floor((a + pi) / (2 * pi));
}

}  // namespace

struct Pump::Impl {
  PumpDesign design;
  int zi = 0, zo = 0;
  const std::vector<Vec2>* inner = nullptr;
  const std::vector<Vec2>* outer = nullptr;
  std::vector<Vec2> inner_normals, outer_normals;  // outward pseudo-normal at each vertex
  std::unique_ptr<ClosestPoint> inner_index, outer_index;
  std::vector<double> tooth_angles_deg;
  // Tooth k's window: outer vertices window_start[k], ... (window_size[k] of them, mod n),
  // with cumulative arc length from the window start.
  std::vector<std::size_t> window_start, window_size;
  std::vector<std::vector<double>> window_s;
  double outer_spacing = 0;  // mean vertex spacing of the outer profile (mm)
  double inner_radius_max = 0;  // largest distance of an inner vertex from its axis (mm)
  std::uint64_t id = next_id();  // identifies this pump in per-thread caches
  static std::uint64_t next_id() {
    static std::atomic<std::uint64_t> counter{0};
    return ++counter;
  }

  Pose inner_pose(double shaft_rad, double extra_rad) const {
    const Placement& p = design.placement;
    return {Vec2{p.eccentricity_mm, 0} + p.inner_offset_mm,
            shaft_rad + p.relative_rotation_deg * deg + extra_rad};
  }
  Pose outer_pose(double shaft_rad) const {
    return {design.placement.outer_offset_mm, shaft_rad * zi / zo};
  }

  // Signed distance from a point (in the outline's own frame) to a closed CCW outline, positive
  // outside it; the side is decided by the segment's normal or, at a vertex, by the bisector of
  // the two edge normals (the pseudo-normal), so it is right for any point, near or far.
  static double signed_distance_to(const std::vector<Vec2>& outline, const std::vector<Vec2>& vertex_normals,
                                   const ClosestPoint& index, Vec2 q, ClosestPoint::Hit* out,
                                   const ClosestPoint::Hit* hint) {
    const auto hit = index.closest(q, hint);
    if (out) *out = hit;
    const std::size_t n = outline.size();
    Vec2 normal;
    if (hit.t <= 0.0) {
      normal = vertex_normals[hit.segment];
    } else if (hit.t >= 1.0) {
      normal = vertex_normals[(hit.segment + 1) % n];
    } else {
      const Vec2 d = outline[(hit.segment + 1) % n] - outline[hit.segment];
      normal = {d.y, -d.x};
    }
    return dot(q - hit.point, normal) >= 0 ? hit.distance : -hit.distance;
  }
  // Distance from a point (inner-rotor frame) to the inner outline, negative inside the rotor.
  double signed_distance(Vec2 q, ClosestPoint::Hit* out = nullptr,
                         const ClosestPoint::Hit* hint = nullptr) const {
    return signed_distance_to(*inner, inner_normals, *inner_index, q, out, hint);
  }
  // Distance from a point (outer-rotor frame) to the outer working outline, negative inside the
  // outer rotor's material (outside the CCW outline).
  double outer_signed_distance(Vec2 q, ClosestPoint::Hit* out = nullptr,
                               const ClosestPoint::Hit* hint = nullptr) const {
    return -signed_distance_to(*outer, outer_normals, *outer_index, q, out, hint);
  }

  Vec2 outer_vertex(int tooth, std::size_t offset) const {
    return (*outer)[(window_start[tooth] + offset) % outer->size()];
  }

  struct ToothSearch {
    const Impl& pump;
    int tooth;
    Pose inner_pose, outer_pose;
    std::vector<double> d;  // cached signed distance per window offset (NaN = not yet)
    // The last query's hit: queries of one tooth are close together, so it is a good hint.
    ClosestPoint::Hit last{};
    bool has_last = false;

    double distance_at(std::size_t i) {
      if (std::isnan(d[i])) {
        d[i] = pump.signed_distance(inner_pose.inverse(outer_pose.apply(pump.outer_vertex(tooth, i))), &last,
                                    has_last ? &last : nullptr);
        has_last = true;
      }
      return d[i];
    }
    // Outer-frame point at window arc length s.
    std::pair<std::size_t, double> locate(double s) const {
      const auto& ws = pump.window_s[tooth];
      std::size_t i = static_cast<std::size_t>(std::upper_bound(ws.begin(), ws.end(), s) - ws.begin());
      i = std::clamp<std::size_t>(i, 1, ws.size() - 1) - 1;
      const double u = std::clamp((s - ws[i]) / (ws[i + 1] - ws[i]), 0.0, 1.0);
      return {i, u};
    }
    Vec2 point_at(double s) const {
      const auto [i, u] = locate(s);
      const Vec2 a = pump.outer_vertex(tooth, i), b = pump.outer_vertex(tooth, i + 1);
      return a + u * (b - a);
    }
    double distance_at_s(double s) const {
      return pump.signed_distance(inner_pose.inverse(outer_pose.apply(point_at(s))));
    }
  };

  // Seal at tooth k: minimum distance from the outer window to the inner outline, located with
  // sub-segment accuracy. The discrete minimum over outer vertices jumps from vertex to vertex
  // as the rotors turn; a parabola through the three samples around it, blended with the one
  // around the runner-up neighbour so that the estimate is continuous when the two swap, gives a
  // seal position that moves continuously (the paper's warning about volume discontinuities).
  //
  // `near`, the seal of the same tooth at a slightly different pose (the contact-rotation
  // search), replaces the coarse scan of the window by a descent from its vertex.
  Seal seal(int k, const Pose& ip, const Pose& op, const Seal* near = nullptr) const {
    const std::size_t n = window_size[k];
    ToothSearch search{*this, k, ip, op, std::vector<double>(n, nan)};
    const std::size_t stride = std::max<std::size_t>(1, n / 24);
    std::size_t best = 0;
    if (near) {
      best = std::min(n - 1, (near->outer_segment + outer->size() - window_start[k]) % outer->size());
      for (bool moved = true; moved;) {
        moved = false;
        for (std::size_t i : {best - 1, best + 1})
          if (i < n && search.distance_at(i) < search.distance_at(best)) best = i, moved = true;
      }
    } else {
      for (std::size_t i = 0; i < n; i += stride)
        if (search.distance_at(i) < search.distance_at(best)) best = i;
      const std::size_t fine_lo = best >= stride ? best - stride : 0, fine_hi = std::min(n - 1, best + stride);
      for (std::size_t i = fine_lo; i <= fine_hi; ++i)
        if (search.distance_at(i) < search.distance_at(best)) best = i;
    }
    const auto& ws = window_s[k];
    // Smooth local model of the gap: weighted least-squares quadratic d(s) = c0 + c1 u + c2 u^2
    // (u = s - centre) over +-4 vertex spacings with biweight weights, which vanish with zero
    // slope at the window edge so that vertices enter and leave the fit continuously. The seal
    // is the centre at which the fitted slope c1 vanishes, found by bracketing: a root, unlike
    // a fixed-point iteration from the discrete minimum, does not depend on which of two tied
    // vertices the search started from. Sampling noise of the polylines (chord sagitta, ~1e-4
    // mm at 0.1 mm spacing on a 6 mm arc) averages out instead of jerking the seal from vertex
    // to vertex.
    const double spacing = outer_spacing;  // one value for all teeth: alike teeth, alike seals
    const double half_width = 4 * spacing;
    struct Fit {
      bool ok = false;
      double c[3] = {0, 0, 0};
    };
    auto fit_at = [&](double centre) {
      Fit f;
      double m[3][3] = {}, r[3] = {};
      const auto first = static_cast<std::size_t>(std::lower_bound(ws.begin(), ws.end(), centre - half_width) - ws.begin());
      int used = 0;
      for (std::size_t i = first; i < n && ws[i] < centre + half_width; ++i) {
        const double u = (ws[i] - centre) / spacing, x = (ws[i] - centre) / half_width;
        const double w = (1 - x * x) * (1 - x * x);
        const double basis[3] = {1, u, u * u};
        for (int p = 0; p < 3; ++p) {
          r[p] += w * basis[p] * search.distance_at(i);
          for (int q = 0; q < 3; ++q) m[p][q] += w * basis[p] * basis[q];
        }
        ++used;
      }
      if (used < 4) return f;  // at the end of the window (a corner seal)
      auto det3 = [](const double a[3][3]) {
        return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
               a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
      };
      const double det = det3(m);
      if (!(std::abs(det) > 0)) return f;
      for (int col = 0; col < 3; ++col) {  // Cramer's rule on the 3x3 normal equations
        double t[3][3];
        for (int p = 0; p < 3; ++p)
          for (int q = 0; q < 3; ++q) t[p][q] = q == col ? r[p] : m[p][q];
        f.c[col] = det3(t) / det;
      }
      f.ok = f.c[2] > 0;
      return f;
    };
    double s_star = ws[best];
    double lo = std::max(ws.front(), ws[best] - spacing), hi = std::min(ws.back(), ws[best] + spacing);
    Fit f_lo = fit_at(lo), f_hi = fit_at(hi);
    if (f_lo.ok && f_hi.ok && f_lo.c[1] < 0 && f_hi.c[1] > 0) {
      double g_lo = f_lo.c[1], g_hi = f_hi.c[1];
      int side = 0;
      for (int it = 0; it < 100 && hi - lo > 1e-13 * spacing; ++it) {  // Illinois regula falsi
        const double mid = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
        const Fit f = fit_at(mid);
        if (!f.ok) break;
        if (f.c[1] == 0) {
          lo = hi = mid;
          break;
        }
        if (f.c[1] > 0) {
          hi = mid, g_hi = f.c[1];
          if (side == -1) g_lo /= 2;
          side = -1;
        } else {
          lo = mid, g_lo = f.c[1];
          if (side == +1) g_hi /= 2;
          side = +1;
        }
      }
      s_star = 0.5 * (lo + hi);
    }
    const auto [i, u] = search.locate(s_star);
    const Vec2 q_outer = search.point_at(s_star);
    const Vec2 q_house = op.apply(q_outer);
    ClosestPoint::Hit hit;
    const double gap = signed_distance(ip.inverse(q_house), &hit);
    Seal seal;
    seal.outer_point = q_house;
    seal.inner_point = ip.apply(hit.point);
    seal.gap_mm = gap;
    seal.outer_segment = (window_start[k] + i) % outer->size();
    seal.outer_t = u;
    seal.inner_segment = hit.segment;
    seal.inner_t = hit.t;
    seal.smooth_gap_mm = smooth_gap(seal, ip, op);
    seal.clearance_mm = std::min({gap, search.distance_at(best), inner_vertex_clearance(seal, ip, op)});
    return seal;
  }

  // The other half of the polyline-to-polyline distance: inner vertices near the seal against
  // the outer outline. Where the inner profile is concave its chords bulge towards the outer
  // tooth, so near a contact an inner vertex can cross an outer chord although every outer
  // vertex is still clear of the inner polyline. Negative inside the outer rotor. The distance
  // is to the whole outer outline (not to the segments next to the seal by index: with vertices
  // spaced unevenly, as spline exports are, a vertex a few indices away lies beyond them and
  // their extended lines put it on the wrong side).
  double inner_vertex_clearance(const Seal& seal, const Pose& ip, const Pose& op) const {
    constexpr long reach = 6;
    const auto ni = static_cast<long>(inner->size()), no = static_cast<long>(outer->size());
    double best = std::numeric_limits<double>::infinity();
    ClosestPoint::Hit hit{};
    bool has_hit = false;
    for (long dj = -reach; dj <= reach + 1; ++dj) {
      const long j = ((static_cast<long>(seal.inner_segment) + dj) % ni + ni) % ni;
      const Vec2 p = op.inverse(ip.apply((*inner)[j]));  // inner vertex in the outer frame
      // The outer segments next to the seal answer for most vertices: the vertex projects into
      // one of them. When the nearest point is a segment end, the true nearest may lie beyond
      // the range (unevenly spaced outlines put far vertices on the wrong side of an extended
      // chord), and the whole outline's AABB tree decides.
      double nearest = std::numeric_limits<double>::infinity(), sign = 1, nearest_t = 0;
      for (long di = -reach; di <= reach; ++di) {
        const long i = ((static_cast<long>(seal.outer_segment) + di) % no + no) % no;
        const Vec2 a = (*outer)[i], b = (*outer)[(i + 1) % no];
        const Vec2 ab = b - a;
        const double t = std::clamp(dot(p - a, ab) / norm2(ab), 0.0, 1.0);
        const double d = norm(p - (a + t * ab));
        if (d < nearest) nearest = d, sign = cross(ab, p - a) >= 0 ? 1.0 : -1.0, nearest_t = t;
      }
      // At a vertex the segment's side is ambiguous too: the pseudo-normal of the tree decides.
      if (nearest_t > 0.0 && nearest_t < 1.0) {
        best = std::min(best, sign * nearest);
        continue;
      }
      best = std::min(best, outer_signed_distance(p, &hit, has_hit ? &hit : nullptr));
      has_hit = true;
    }
    return best;
  }

  // Gap at a seal between smooth local reconstructions of the two profiles rather than between
  // their chords: each profile is replaced near the seal by the circles through three
  // neighbouring vertices, blended along the segment so that the result stays continuous as the
  // seal passes a vertex. The chords' sagitta (spacing^2 / 8 rho: 0.8 um at 0.1 mm spacing on the
  // 1.5 mm radius of the inner lobe tips, against a 30 um clearance) drops to third order.
  double smooth_gap(const Seal& seal, const Pose& ip, const Pose& op) const {
    const std::size_t ni = inner->size(), no = outer->size();
    auto v = [&](const std::vector<Vec2>& pts, std::size_t n, std::size_t i, long d) {
      return pts[(i + n + static_cast<std::size_t>(d + static_cast<long>(n))) % n];
    };
    // The outer point moved from the chord onto the blended local circles (outer frame).
    const std::size_t i = seal.outer_segment;
    const Vec2 q = op.inverse(seal.outer_point);
    auto onto = [&](long first) {
      const auto c = circle_through(v(*outer, no, i, first), v(*outer, no, i, first + 1), v(*outer, no, i, first + 2));
      if (!c) return q;
      const Vec2 r = q - c->first;
      return c->first + r * (c->second / norm(r));
    };
    const Vec2 x = ip.inverse(op.apply((1 - seal.outer_t) * onto(-1) + seal.outer_t * onto(0)));
    // Signed distance from it to the blended local circles of the inner profile (inner frame).
    const std::size_t j = seal.inner_segment;
    auto distance = [&](long first) {
      const Vec2 a = v(*inner, ni, j, first), b = v(*inner, ni, j, first + 1), c = v(*inner, ni, j, first + 2);
      const auto circle = circle_through(a, b, c);
      if (!circle) {  // straight: distance to the chord line, positive outside (right of it)
        const Vec2 d = c - a;
        return -cross(d, x - a) / norm(d);
      }
      const double from_centre = norm(x - circle->first);
      return cross(b - a, c - b) > 0 ? from_centre - circle->second : circle->second - from_centre;
    };
    return (1 - seal.inner_t) * distance(-1) + seal.inner_t * distance(0);
  }

  // Tightest seal at a drive-rotor rotation: on the smooth reconstruction of the profiles
  // (smooth in the rotation, so the contact rotation and with it the volumes are smooth in angle),
  // or on the polylines themselves.
  // Only the teeth in `teeth` (all if empty). `seals` (z_o entries) holds each tooth's seal
  // at a nearby pose to start from, if not empty, and receives the new ones.
  double min_gap(double shaft_rad, double extra_rad, bool smooth, std::vector<Seal>& seals,
                 const std::vector<int>& teeth = {}) const {
    const Pose ip = inner_pose(shaft_rad, extra_rad), op = outer_pose(shaft_rad);
    double g = std::numeric_limits<double>::infinity();
    const bool warm = !seals.empty();
    seals.resize(static_cast<std::size_t>(zo));
    for (int i = 0; i < (teeth.empty() ? zo : static_cast<int>(teeth.size())); ++i) {
      const int k = teeth.empty() ? i : teeth[static_cast<std::size_t>(i)];
      Seal& s = seals[static_cast<std::size_t>(k)];
      s = seal(k, ip, op, warm ? &s : nullptr);
      g = std::min(g, smooth ? s.smooth_gap_mm : s.clearance_mm);
    }
    return g;
  }

  // Contact on the smooth profiles where the polylines then stay clear (the chambers must remain
  // simple polygons), else on the polylines.
  // The answer is checked with seals searched afresh (cold): the warm-started descents can stop
  // in a neighbouring local minimum and miss a tighter spot, and the root search only follows the
  // teeth that could be tightest. If the check finds an overlap, the polyline contact is solved
  // again from there with the fresh seals.
  // `seals_there` receives the seals at the answer, searched afresh: the check's own, so that the
  // caller need not search them again.
  // `near`, a snapshot at a nearby shaft angle, starts the smooth search from its rotation and its
  // seals instead of from the nominal phase and a scan of every tooth: the root is the same (to
  // the search's tolerance, 1e-10 mm of gap: G78 with centring errors moves by 4e-10 deg), found
  // in fewer and cheaper evaluations. The cold check stays.
  double contact_rotation(double shaft_rad, std::vector<Seal>& seals_there, const Snapshot* near) const {
    const double sense = design.placement.outer_drives ? -1.0 : 1.0;
    const bool warm = near && near->seals.size() == static_cast<std::size_t>(zo);
    std::vector<Seal> seals = warm ? near->seals : std::vector<Seal>{};
    double x = contact_rotation(shaft_rad, true, seals, warm ? sense * near->contact_rotation_deg * deg : 0.0);
    std::vector<Seal> fresh;
    auto accept = [&] {
      seals_there = std::move(fresh);
      return x;
    };
    if (min_gap(shaft_rad, x, false, fresh) > 0) return accept();
    seals.clear();
    x = contact_rotation(shaft_rad, false, seals, 0.0);
    for (int attempt = 0; attempt < 4; ++attempt) {
      fresh.clear();
      if (min_gap(shaft_rad, x, false, fresh) > 0) return accept();
      x = contact_rotation(shaft_rad, false, fresh, sense * x);
    }
    fresh.clear();
    min_gap(shaft_rad, x, false, fresh);
    return accept();  // the interference check reports what is left
  }
  // The drive rotor's rotation at a shaft angle (the contact rotation, or none) and the seals there.
  std::pair<double, std::vector<Seal>> placed_seals(double shaft_rad, const Snapshot* near = nullptr) const {
    std::vector<Seal> seals;
    const double extra = design.placement.contact_rotation ? contact_rotation(shaft_rad, seals, near) : 0.0;
    if (seals.empty()) min_gap(shaft_rad, extra, false, seals);
    return {extra, std::move(seals)};
  }

  // Drive-rotor rotation that leaves exactly contact_gap at the tightest seal of the driving
  // flank (paper fig. 5). The search runs in "closing" coordinates x (x > 0 turns the inner rotor
  // so that the driving flank closes: forward when the inner rotor drives, backward when the
  // outer one does). The feasible rotations, where every seal keeps the contact gap, form an
  // interval [x_lo, x_hi]; the answer is x_hi, reached from any start: forward from inside it,
  // back from beyond it (overlap on the driving flank), or across it from before it (overlap on
  // the trailing flank, e.g. a centring error larger than the clearance).
  // Every evaluation starts from the seals of the previous one (`seals`): the rotation changes
  // little between them, so each seal is found by a short descent instead of a scan.
  double contact_rotation(double shaft_rad, bool smooth, std::vector<Seal>& seals, double start) const {
    const double target = design.placement.contact_gap_mm;
    const double sense = design.placement.outer_drives ? -1.0 : 1.0;
    auto f = [&](double x) { return min_gap(shaft_rad, sense * x, smooth, seals) - target; };
    constexpr double limit = 10 * deg;
    double a = start, fa = f(start);
    const double gap_at_nominal_phase = fa + target;
    if (std::abs(fa) < 1e-9) return sense * start;
    double tried_lo = start, tried_hi = start;
    auto tried = [&](double x) { tried_lo = std::min(tried_lo, x), tried_hi = std::max(tried_hi, x); };
    auto no_contact = [&](const std::string& why) {
      return GeometryError(fmt::format(
          "contact rotation at shaft angle {:.4f} deg: {} (drive-rotor rotations tried from {:.4f} to {:.4f} deg; "
          "min gap {:.5f} mm at the nominal phase): check the clearances, centring errors, tooth count and units",
          shaft_rad / deg, why, sense * tried_lo / deg, sense * tried_hi / deg, gap_at_nominal_phase));
    };
    double b = a, fb = fa;
    std::vector<Seal> seals_at_a = seals;
    bool bracketed = false;
    if (fa < 0) {
      // Overlap at the start: secant steps towards the side where the gap opens, aiming a little
      // inside the feasible interval (gap = 2 x contact gap).
      const double h = std::max(1e-9, std::abs(fa) / (20 * std::max(inner_radius_max, 1.0)));
      double slope = (f(start + h) - f(start - h)) / (2 * h);
      tried(start + h), tried(start - h);
      if (!(slope != 0)) throw no_contact("the tightest seal does not move when the drive rotor turns");
      const double direction = slope > 0 ? 1 : -1;
      double x = start, fx = fa;
      for (int i = 0;; ++i) {
        const double xn = x + (target - fx) / slope;
        tried(xn);
        if (std::abs(xn) > limit || i == 60) throw no_contact("the rotors interfere at every rotation tried");
        const double fxn = f(xn);
        if (fxn > 0) {
          a = xn, fa = fxn, seals_at_a = seals;
          break;
        }
        const double new_slope = (fxn - fx) / (xn - x);
        if (!(new_slope * direction > 0)) {
          // The step crossed the gap's crest: the play, if there is any, lies between x and xn.
          // Golden-section search for the crest, stopping as soon as it clears.
          const double g = (std::sqrt(5.0) - 1) / 2;
          double lo = x, hi = xn;
          bool found = false;
          for (int it = 0; it < 60 && !found; ++it) {
            const double c = hi - g * (hi - lo), d = lo + g * (hi - lo);
            const double fc = f(c), fd = f(d);
            tried(c), tried(d);
            if (fc > 0 || fd > 0) {
              a = fc > fd ? c : d, fa = std::max(fc, fd), found = true;
              f(a), seals_at_a = seals;
            } else if (fc > fd) {
              hi = d;
            } else {
              lo = c;
            }
          }
          if (!found)
            throw no_contact("the rotors interfere on both flanks at once (no rotation clears both)");
          break;
        }
        slope = new_slope;
        x = xn, fx = fxn;
      }
      if (direction < 0) b = x, fb = fx, bracketed = true;  // just beyond the driving-flank contact
    }
    if (!bracketed) {
      // Forward from inside the feasible interval to the driving-flank contact.
      double step = std::max(std::abs(fa), 1e-5) / 20.0;  // rad, gap over a ~20 mm lever
      b = a, fb = fa;
      for (int i = 0; i < 40 && fb > 0; ++i) {
        a = b, fa = fb, seals_at_a = seals;
        b = a + step;
        tried(b);
        fb = f(b);
        step *= 2;
        if (std::abs(b) > limit) break;
      }
      if (fb > 0) throw no_contact("no rotation closes the driving flank: the rotors never meet");
    }
    // Within the bracket a rotation moves every inner-rotor point by at most r_max |b - a|, so
    // a seal's gap changes at most by that much: teeth whose gap at one end exceeds the
    // tightest one there by more than twice that can never be the tightest inside the bracket,
    // and the root search looks at the few others only (the gap is not exactly a distance
    // function: a safety factor of 2 on the bound).
    const double reach = 2 * 2 * inner_radius_max * std::abs(b - a);
    std::vector<int> candidates;
    for (int k = 0; k < zo; ++k) {
      const Seal& s = seals_at_a[static_cast<std::size_t>(k)];
      if ((smooth ? s.smooth_gap_mm : s.clearance_mm) <= fa + target + reach) candidates.push_back(k);
    }
    auto g = [&](double x) { return min_gap(shaft_rad, sense * x, smooth, seals, candidates) - target; };
    return sense * illinois_root(g, a, fa, b, fb, 1e-13, 1e-10, 100);
  }

  // Gap length l_t at seal k: distance between the points either side of the seal where the gap
  // has opened to h_t (1 + t) (paper figure 4C).
  double gap_length(int k, const Seal& s, const Pose& ip, const Pose& op) const {
    if (s.gap_mm <= 0) return 0;
    const double target = s.gap_mm * (1 + design.gap_length_factor);
    ToothSearch search{*this, k, ip, op, std::vector<double>(window_size[k], nan)};
    const auto& ws = window_s[k];
    const std::size_t n = window_size[k];
    const std::size_t offset = (s.outer_segment + outer->size() - window_start[k]) % outer->size();
    const double s0 = ws[offset] + s.outer_t * (ws[offset + 1] - ws[offset]);
    auto crossing = [&](long dir) {
      double s_prev = s0, d_prev = s.gap_mm;
      for (long i = dir > 0 ? static_cast<long>(offset) + 1 : static_cast<long>(offset);
           i >= 0 && i < static_cast<long>(n); i += dir) {
        const double si = ws[i];
        if ((si - s0) * static_cast<double>(dir) <= 0) continue;  // the vertex at the seal itself
        const double di = search.distance_at(static_cast<std::size_t>(i));
        if (di >= target) {
          // Locate the crossing on the polylines themselves (Illinois regula falsi on the exact
          // distance at interpolated points), not by interpolating between vertex samples.
          const double at = illinois_root([&](double x) { return search.distance_at_s(x) - target; }, s_prev,
                                          d_prev - target, si, di - target, 1e-9 * outer_spacing, 0.0, 40);
          return search.point_at(at);
        }
        s_prev = si, d_prev = di;
      }
      return search.point_at(dir > 0 ? ws[n - 1] : ws[0]);  // gap never opened that far
    };
    return norm(crossing(+1) - crossing(-1));
  }
  // Lubrication integrals of the tip gap at seal k (docs/theory-solver.md, "Tip gaps"): along
  // the outer window from the seal outwards on both sides, I3 = int ds / h^3 and I2 = int ds / h^2
  // over the thin film, h < film_cutoff h_t. A steady 1-D Reynolds film passes
  //   q = (p_k - p_k+1) / (12 mu I3) + U h_m / 2,  h_m = I2 / I3,  U the sum of the wall speeds,
  // so the table stores the conductance 1 / I3 (mm2) and h_m (mm). The polyline distances are
  // shifted by the seal's smooth-minus-polyline gap, so that the film's minimum is h_t.
  // The integrands fall off as s^-6 and s^-4 beyond the contact half-width: the cut-off moves
  // 1/I3 by < 0.1 % and h_m by < 2 % between 10 h_t and 40 h_t (tests/unit/test_films.cpp).
  static constexpr double film_cutoff = 20;
  std::tuple<double, double, double> gap_film(int k, const Seal& s, const Pose& ip, const Pose& op) const {
    const double ht = std::max(s.smooth_gap_mm, 0.0);
    if (!(ht > 0) || s.gap_mm <= 0) return {0.0, 0.0, 0.0};
    const double shift = ht - s.gap_mm;
    ToothSearch search{*this, k, ip, op, std::vector<double>(window_size[k], nan)};
    const auto& ws = window_s[k];
    const std::size_t n = window_size[k];
    const std::size_t offset = (s.outer_segment + outer->size() - window_start[k]) % outer->size();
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
                                       : signed_distance(ip.inverse(op.apply(search.point_at(sb))), &search.last,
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
};


Pump::Pump(PumpDesign design) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.design = std::move(design);
  const PumpDesign& d = m.design;
  if (d.inner_teeth < 3)
    throw InputError(fmt::format("inner_teeth = {} must be at least 3", d.inner_teeth));
  if (!(d.width_mm > 0)) throw InputError(fmt::format("width_mm = {} must be > 0", d.width_mm));
  if (!(d.gap_length_factor > 0))
    throw InputError(fmt::format("gap length factor t = {} must be > 0", d.gap_length_factor));
  m.zi = d.inner_teeth;
  m.zo = d.inner_teeth + 1;
  m.inner = &m.design.inner.points;
  m.outer = &m.design.outer.points;
  m.design.inner = validated(m.design.inner, "inner rotor");
  m.design.outer = validated(m.design.outer, "outer rotor");
  m.design.suction = validated(m.design.suction, "suction port");
  m.design.delivery = validated(m.design.delivery, "delivery port");
  for (const Groove& g : m.design.grooves)
    if (g.centreline.size() < 2 || !(g.length_mm() > 0) || !(g.width_mm > 0) ||
        !(g.depth_mm > 0 || g.section_law_mm2.size() >= 2) || (g.port != 0 && g.port != 1))
      throw InputError(fmt::format("{}: a groove needs a centreline of positive length, a width and a depth > 0 and "
                                   "port 0 or 1 (got {} points, {} mm long, {} mm wide, {} mm deep, port {})",
                                   g.name, g.centreline.size(), g.length_mm(), g.width_mm, g.depth_mm, g.port));

  // Both outlines must be star-shaped about their axes (the tooth windows are polar-angle
  // ranges); sub-micrometre back-steps of spline exports are smoothed away.
  m.design.inner = tidy_rotor_outline(std::move(m.design.inner), "inner rotor");
  m.design.outer = tidy_rotor_outline(std::move(m.design.outer), "outer rotor");
  // A wrong tooth count would show up later as interference: name it here instead.
  for (const auto& [profile, teeth, what] : {std::tuple{&m.design.inner, m.zi, "inner"}, std::tuple{&m.design.outer, m.zo, "outer"}}) {
    const int found = rotational_symmetry(profile->points);
    if (found >= 3 && found != teeth)
      throw InputError(fmt::format("{}: the {} rotor outline has {} teeth (it repeats every {:.2f} deg), but inner_teeth = "
                                   "{} means {} {} teeth: set inner_teeth = {}",
                                   profile->source.empty() ? "<memory>" : profile->source, what, found, 360.0 / found, m.zi,
                                   teeth, what, std::string(what) == "inner" ? found : found - 1));
  }

  const std::size_t no = m.outer->size();
  auto pseudo_normals = [](const std::vector<Vec2>& pts) {
    const std::size_t n = pts.size();
    std::vector<Vec2> normals(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 before = pts[i] - pts[(i + n - 1) % n], after = pts[(i + 1) % n] - pts[i];
      normals[i] = unit(Vec2{before.y, -before.x}) + unit(Vec2{after.y, -after.x});
    }
    return normals;
  };
  m.inner_normals = pseudo_normals(*m.inner);
  m.outer_normals = pseudo_normals(*m.outer);
  m.inner_index = std::make_unique<ClosestPoint>(*m.inner);
  m.outer_index = std::make_unique<ClosestPoint>(*m.outer);
  m.outer_spacing = perimeter(*m.outer) / static_cast<double>(no);
  for (const Vec2& p : *m.inner) m.inner_radius_max = std::max(m.inner_radius_max, norm(p));
  // The faces' films need rotor material: the bore inside the inner rotor, the rim outside the
  // outer rotor's working outline (and not so far out that the film grid loses the rotors).
  if (const auto& f = m.design.faces) {
    double inner_min = 1e300, outer_max = 0;
    for (const Vec2& p : *m.inner) inner_min = std::min(inner_min, norm(p));
    for (const Vec2& p : *m.outer) outer_max = std::max(outer_max, norm(p));
    if (!(f->bore_radius_mm >= 0 && f->bore_radius_mm < inner_min))
      throw InputError(fmt::format("[faces] bore_radius_mm = {} must be below the inner rotor's smallest radius {:.4f} mm "
                                   "(the root of its teeth): the face needs material around the bore",
                                   f->bore_radius_mm, inner_min));
    if (!(f->rim_radius_mm > outer_max && f->rim_radius_mm < 4 * outer_max))
      throw InputError(fmt::format("[faces] rim_radius_mm = {} must lie between the outer rotor's working outline ({:.4f} mm "
                                   "from its axis) and 4 times that: the outer rotor's outside radius",
                                   f->rim_radius_mm, outer_max));
  }

  // Outer teeth: the tip of tooth k is the vertex nearest the axis within +-half a pitch of
  // its nominal direction 360 k / z_o (tooth 0 on +x).
  std::vector<std::size_t> tips(m.zo, no);
  for (std::size_t i = 0; i < no; ++i) {
    const Vec2 p = (*m.outer)[i];
    const double a = std::atan2(p.y, p.x);
    const int k = static_cast<int>(std::lround(a / (2 * pi / m.zo) + m.zo)) % m.zo;
    if (tips[k] == no || norm2(p) < norm2((*m.outer)[tips[k]])) tips[k] = i;
  }
  for (int k = 0; k < m.zo; ++k) {
    if (tips[k] == no)
      throw GeometryError(fmt::format("{}: no outer tooth found near {:.1f} deg; the case says "
                                      "z_i = {}, so the outer rotor needs {} teeth",
                                      d.outer.source, 360.0 * k / m.zo, m.zi, m.zo));
    const Vec2 p = (*m.outer)[tips[k]];
    m.tooth_angles_deg.push_back(std::atan2(p.y, p.x) / deg);
  }
  // Windows run between the bisectors of neighbouring tips.
  auto angle_of = [&](std::size_t i) { return std::atan2((*m.outer)[i].y, (*m.outer)[i].x); };
  std::vector<std::size_t> boundaries(m.zo);  // first vertex of tooth k's window
  for (int k = 0; k < m.zo; ++k) {
    const int prev = (k + m.zo - 1) % m.zo;
    double a_prev = m.tooth_angles_deg[prev] * deg, a_k = m.tooth_angles_deg[k] * deg;
    const double bisector = a_prev + 0.5 * wrap_angle(a_k - a_prev);
    std::size_t i = tips[k];
    while (wrap_angle(angle_of(i) - bisector) > 0) i = (i + no - 1) % no;
    boundaries[k] = (i + 1) % no;
  }
  for (int k = 0; k < m.zo; ++k) {
    const std::size_t start = boundaries[k], end = boundaries[(k + 1) % m.zo];
    const std::size_t size = (end + no - start) % no + 1;  // include the next window's first vertex
    if (size < 5)
      throw GeometryError(fmt::format("{}: outer tooth {} has only {} points; refine the profile",
                                      d.outer.source, k, size));
    m.window_start.push_back(start);
    m.window_size.push_back(size);
    std::vector<double> s(size, 0.0);
    for (std::size_t j = 1; j < size; ++j)
      s[j] = s[j - 1] + norm((*m.outer)[(start + j) % no] - (*m.outer)[(start + j - 1) % no]);
    m.window_s.push_back(std::move(s));
  }
}

Pump::~Pump() = default;
Pump::Pump(Pump&&) noexcept = default;

const PumpDesign& Pump::design() const { return impl_->design; }
int Pump::chambers() const { return impl_->zo; }
double Pump::period_deg() const { return 360.0 * impl_->zo / impl_->zi; }
const std::vector<double>& Pump::outer_tooth_angles_deg() const { return impl_->tooth_angles_deg; }

Snapshot Pump::seals(double shaft_angle_deg, const Snapshot* near) const {
  const Impl& m = *impl_;
  Snapshot snap;
  snap.shaft_angle_deg = shaft_angle_deg;
  const double shaft = shaft_angle_deg * deg;
  double extra = 0;
  std::tie(extra, snap.seals) = m.placed_seals(shaft, near);
  snap.contact_rotation_deg = extra / deg;
  snap.inner_pose = m.inner_pose(shaft, extra);
  snap.outer_pose = m.outer_pose(shaft);
  for (int k = 0; k < m.zo; ++k) {
    const Seal& s = snap.seals[k];
    if (s.clearance_mm <= 0)
      throw GeometryError(fmt::format(
          "the rotors interfere at shaft angle {:.4f} deg: outer tooth {} enters the inner rotor "
          "by {:.5f} mm at ({:.4f}, {:.4f}) mm (housing frame){}",
          shaft_angle_deg, k, -s.clearance_mm, s.outer_point.x, s.outer_point.y,
          m.design.placement.contact_rotation ? "" : "; enable contact_rotation or check the clearances"));
  }
  return snap;
}

std::vector<Interference> Pump::scan_interference(int steps) const {
  const Impl& m = *impl_;
  std::vector<Interference> found;
  bool open = false;
  for (int j = 0; j < steps; ++j) {
    const double angle = period_deg() * j / steps;
    Interference here;
    bool bad = false;
    try {
      const double shaft = angle * deg;
      const std::vector<Seal> seals = m.placed_seals(shaft).second;
      for (int k = 0; k < m.zo; ++k) {
        const Seal& s = seals[static_cast<std::size_t>(k)];
        if (s.clearance_mm <= 0 && -s.clearance_mm > here.depth_mm)
          bad = true, here.depth_mm = -s.clearance_mm, here.tooth = k, here.location_mm = s.outer_point;
      }
    } catch (const GeometryError& e) {  // e.g. no contact rotation closes the clearance
      bad = true;
      here.reason = e.what();
    }
    if (!bad) {
      open = false;
      continue;
    }
    if (!open) {
      here.from_deg = here.to_deg = here.worst_at_deg = angle;
      found.push_back(here);
      open = true;
      continue;
    }
    Interference& range = found.back();
    range.to_deg = angle;
    if (here.depth_mm > range.depth_mm)
      range.depth_mm = here.depth_mm, range.tooth = here.tooth, range.location_mm = here.location_mm, range.worst_at_deg = angle;
  }
  return found;
}

void Pump::check_no_interference(int steps) const {
  const auto ranges = scan_interference(steps);
  if (ranges.empty()) return;
  std::string list;
  for (const auto& r : ranges)
    list += r.reason.empty()
                ? fmt::format("\n  - {:.3f} .. {:.3f} deg: outer tooth {} enters the inner rotor by up to {:.5f} mm "
                              "(at {:.3f} deg, near ({:.4f}, {:.4f}) mm in the housing frame)",
                              r.from_deg, r.to_deg, r.tooth, r.depth_mm, r.worst_at_deg, r.location_mm.x, r.location_mm.y)
                : fmt::format("\n  - {:.3f} .. {:.3f} deg: {}", r.from_deg, r.to_deg, r.reason);
  throw GeometryError(fmt::format("the rotors interfere in {} angle range{} over one outer-rotor revolution:{}{}",
                                  ranges.size(), ranges.size() > 1 ? "s" : "", list,
                                  impl_->design.placement.contact_rotation
                                      ? ""
                                      : "\n  (enable contact_rotation, or check clearances, centring errors and placement)"));
}

Snapshot Pump::evaluate(double shaft_angle_deg, const Snapshot* near) const {
  return evaluate_chambers(shaft_angle_deg, true, near);
}

Snapshot Pump::evaluate_ports(double shaft_angle_deg) const { return evaluate_chambers(shaft_angle_deg, false, nullptr); }

Snapshot Pump::evaluate_chambers(double shaft_angle_deg, bool all_features, const Snapshot* near) const {
  const Impl& m = *impl_;
  Snapshot snap = seals(shaft_angle_deg, near);
  const auto& inner = *m.inner;
  const auto& outer = *m.outer;
  const std::size_t ni = inner.size(), no = outer.size();
  // The exact port polygons are built once per thread and pump, not at every angle.
  thread_local struct {
    std::uint64_t pump = 0;
    std::unique_ptr<exact::Clipper> clipper;
  } cache;
  if (cache.pump != m.id || !cache.clipper) {
    cache.clipper = std::make_unique<exact::Clipper>(
        std::vector<std::vector<Vec2>>{m.design.suction.points, m.design.delivery.points},
        m.design.exact_port_booleans);
    cache.pump = m.id;
  }
  const exact::Clipper& clipper = *cache.clipper;
  const Pose& ip = snap.inner_pose;
  const Pose& op = snap.outer_pose;
  snap.chamber_polygons.resize(m.zo);
  snap.chambers.resize(m.zo);
  for (int k = 0; k < m.zo; ++k) {
    const Seal& a = snap.seals[k];
    const Seal& b = snap.seals[(k + 1) % m.zo];
    // Outline, counter-clockwise: along the outer rotor from seal k to seal k+1, across the gap,
    // back along the inner rotor to seal k, across the gap again.
    std::vector<Vec2>& poly = snap.chamber_polygons[k];
    auto push = [&](Vec2 p) {
      if (poly.empty() || norm2(p - poly.back()) > 1e-24) poly.push_back(p);
    };
    push(a.outer_point);
    for (std::size_t i = (a.outer_segment + 1) % no;; i = (i + 1) % no) {
      push(op.apply(outer[i]));
      if (i == b.outer_segment) break;
    }
    push(b.outer_point);
    const std::size_t outer_wall_end = poly.size();  // poly[0, outer_wall_end): the outer wall
    push(b.inner_point);
    const std::size_t inner_wall_begin = poly.size() - 1;
    for (std::size_t i = b.inner_segment;; i = (i + ni - 1) % ni) {
      if (i == a.inner_segment) break;
      push(ip.apply(inner[i]));
    }
    push(a.inner_point);
    if (norm2(poly.front() - poly.back()) <= 1e-24) poly.pop_back();
    if (!exact::is_simple_by_box_tree(poly))
      throw GeometryError(fmt::format(
          "chamber {} at shaft angle {:.4f} deg is not a simple polygon: {} (housing frame; {} outer-wall and {} "
          "inner-wall points); its seals: tooth {} gap {:.5f} mm at ({:.4f}, {:.4f}) mm, tooth {} gap {:.5f} mm "
          "at ({:.4f}, {:.4f}) mm. The rotors interfere between the seals, or a seal was not found where the "
          "rotors come closest (check profiles, clearances and placement)",
          k, shaft_angle_deg, describe_crossing(poly), outer_wall_end, poly.size() - outer_wall_end, k, a.gap_mm,
          a.outer_point.x, a.outer_point.y, (k + 1) % m.zo, b.gap_mm, b.outer_point.x, b.outer_point.y));

    ChamberFeatures& f = snap.chambers[k];
    // Pressure on each wall: the outward normal of the CCW chamber times ds is (dy, -dx) per
    // edge; its moment about the rotor axis is exact at the edge midpoint (linear in position).
    auto wall_torque = [&](std::size_t from, std::size_t to, Vec2 axis) {
      double torque = 0;
      for (std::size_t i = from; i + 1 < to; ++i) {
        const Vec2 d = poly[i + 1] - poly[i];
        torque += cross(0.5 * (poly[i] + poly[i + 1]) - axis, Vec2{d.y, -d.x});
      }
      return torque * m.design.width_mm;
    };
    const Vec2 outer_chord = b.outer_point - a.outer_point, inner_chord = a.inner_point - b.inner_point;
    f.force_outer_mm2 = m.design.width_mm * Vec2{outer_chord.y, -outer_chord.x};
    f.force_inner_mm2 = m.design.width_mm * Vec2{inner_chord.y, -inner_chord.x};
    f.torque_outer_mm3 = wall_torque(0, outer_wall_end, op.origin);
    f.torque_inner_mm3 = wall_torque(inner_wall_begin, poly.size(), ip.origin);
    f.area_mm2 = signed_area(poly);
    f.volume_mm3 = f.area_mm2 * m.design.width_mm;
    const std::vector<exact::Overlap> overlaps = clipper.intersect(poly);
    for (std::size_t port = 0; port < 2; ++port) {
      const exact::Overlap& o = overlaps[port];
      f.port_area_mm2[port] = o.area_mm2;
      f.port_perimeter_mm[port] = o.perimeter_mm;
      f.port_dh_mm[port] = o.perimeter_mm > 0 ? 4 * o.area_mm2 / o.perimeter_mm : 0.0;
    }
    for (const Groove& g : m.design.grooves) {
      const GrooveConnection c = groove_connection(g, poly);
      if (!(c.area_mm2 > 0)) continue;
      const int port = g.port;
      // Parallel paths: areas add, hydraulic diameters area-weighted (exact in the orifice law's
      // laminar limit, where the flow goes with A D_H, and its turbulent one, with A).
      auto blend = [&](double& area, double& dh) {
        dh = (area * dh + c.area_mm2 * c.dh_mm) / (area + c.area_mm2);
        area += c.area_mm2;
      };
      blend(f.groove_area_mm2[port], f.groove_dh_mm[port]);
      blend(f.port_area_mm2[port], f.port_dh_mm[port]);
    }
    if (!all_features) continue;  // port timing needs no gap or force features
    const int lead = (k + 1) % m.zo;
    // At a contact the smooth reconstruction can dip below zero by the profiles' resolution
    // (the contact is solved on the polylines, which must stay clear): a closed seal, h_t = 0.
    f.gap_height_mm = std::max(b.smooth_gap_mm, 0.0);
    f.gap_length_mm = m.gap_length(lead, b, ip, op);
    std::tie(f.gap_film_conductance_mm2, f.gap_mean_height_mm, f.gap_shear_integral) = m.gap_film(lead, b, ip, op);
    f.gap_inner_radius_mm = norm(b.inner_point - ip.origin);
    f.gap_outer_radius_mm = norm(b.outer_point - op.origin);
    const Vec2 along = unit(rotate(outer[(b.outer_segment + 1) % no] - outer[b.outer_segment], op.angle_rad()));
    f.gap_inner_wall_speed_mm_per_rad = dot(perp(b.inner_point - ip.origin), along);
    f.gap_outer_wall_speed_mm_per_rad = dot(perp(b.outer_point - op.origin), along) * m.zi / m.zo;
    f.gap_direction = along;
    f.gap_midpoint = 0.5 * (b.inner_point + b.outer_point);
  }
  return snap;
}

}  // namespace gerosim::geometry
