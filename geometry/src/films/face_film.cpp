// Lateral films as networks: finite volumes on a Cartesian grid (face_film.hpp).
#include "gerosim/geometry/face_film.hpp"

#include <fmt/format.h>

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "gerosim/core/error.hpp"

namespace gerosim::geometry {

namespace {

// Crossings of a closed polygon with the grid lines: along rows (y = const, crossing x values)
// or columns (x = const, crossing y values), sorted per line. The half-open rule counts a vertex
// on a line once, so that odd/even parity is the inside test.
struct Crossings {
  std::vector<std::vector<double>> lines;
  Crossings(const std::vector<Vec2>& poly, bool rows, double origin, double cell, int count) : lines(static_cast<std::size_t>(count)) {
    const std::size_t n = poly.size();
    for (std::size_t e = 0; e < n; ++e) {
      Vec2 p = poly[e], q = poly[(e + 1) % n];
      if (!rows) std::swap(p.x, p.y), std::swap(q.x, q.y);  // columns: the same with x and y swapped
      const double lo = std::min(p.y, q.y), hi = std::max(p.y, q.y);
      // Lines j with centre c_j = origin + (j + 0.5) cell in [lo, hi).
      const int first = std::max(0, static_cast<int>(std::ceil((lo - origin) / cell - 0.5)));
      const int last = std::min(count - 1, static_cast<int>(std::ceil((hi - origin) / cell - 0.5)) - 1);
      for (int j = first; j <= last; ++j) {
        const double c = origin + (j + 0.5) * cell;
        if ((p.y <= c) == (q.y <= c)) continue;
        lines[static_cast<std::size_t>(j)].push_back(p.x + (c - p.y) * (q.x - p.x) / (q.y - p.y));
      }
    }
    for (auto& line : lines) std::sort(line.begin(), line.end());
  }
  bool inside(int line, double at) const {
    const auto& l = lines[static_cast<std::size_t>(line)];
    return (std::lower_bound(l.begin(), l.end(), at) - l.begin()) % 2 == 1;
  }
  /// The crossing between a and b on this line nearest to a, if any.
  std::optional<double> between(int line, double a, double b) const {
    const auto& l = lines[static_cast<std::size_t>(line)];
    const double lo = std::min(a, b), hi = std::max(a, b);
    auto it = std::lower_bound(l.begin(), l.end(), lo);
    std::optional<double> best;
    for (; it != l.end() && *it <= hi; ++it)
      if (!best || std::abs(*it - a) < std::abs(*best - a)) best = *it;
    return best;
  }
};

// Where the segment from a to b crosses the circle |x - c| = r nearest to a (fraction of a->b).
std::optional<double> circle_crossing(Vec2 a, Vec2 b, Vec2 c, double r) {
  const Vec2 d = b - a, f = a - c;
  const double A = dot(d, d), B = 2 * dot(f, d), C = dot(f, f) - r * r;
  const double disc = B * B - 4 * A * C;
  if (disc < 0) return std::nullopt;
  std::optional<double> best;
  for (double t : {(-B - std::sqrt(disc)) / (2 * A), (-B + std::sqrt(disc)) / (2 * A)})
    if (t >= 0 && t <= 1 && (!best || t < *best)) best = t;
  return best;
}

}  // namespace

FaceNetwork solve_face_film(const FaceLayout& L) {
  if (L.cells_across < 16) throw InputError(fmt::format("face film cells_across = {} is too few: use at least 16", L.cells_across));
  if (!(L.rim_radius_mm > 0) || !(L.bore_radius_mm >= 0))
    throw InputError(fmt::format("face film: rim radius {} mm and bore radius {} mm must be > 0 and >= 0", L.rim_radius_mm,
                                 L.bore_radius_mm));
  const int nc = static_cast<int>(L.chambers.size());
  const int suction = nc, delivery = nc + 1, drain = nc + 2, regions = nc + 3;
  constexpr int film_inner = -1, film_outer = -2, wall = -3;
  const int n = L.cells_across + 2;
  const double cell = 2 * L.rim_radius_mm / L.cells_across;
  const Vec2 origin = L.outer_centre - Vec2{0.5 * n * cell, 0.5 * n * cell};
  auto centre = [&](int i, int j) { return origin + Vec2{(i + 0.5) * cell, (j + 0.5) * cell}; };

  const Crossings inner_rows(L.inner_outline, true, origin.y, cell, n), inner_cols(L.inner_outline, false, origin.x, cell, n);
  const Crossings outer_rows(L.outer_outline, true, origin.y, cell, n), outer_cols(L.outer_outline, false, origin.x, cell, n);
  std::vector<Crossings> kidney_rows, kidney_cols, chamber_rows;
  for (std::size_t p = 0; p < 2; ++p) {
    const std::vector<Vec2> none;
    const auto& poly = p < L.kidneys.size() ? L.kidneys[p] : none;
    kidney_rows.emplace_back(poly, true, origin.y, cell, n);
    kidney_cols.emplace_back(poly, false, origin.x, cell, n);
  }
  for (const auto& c : L.chambers) chamber_rows.emplace_back(c, true, origin.y, cell, n);

  // Labels: a region index (Dirichlet), film of either rotor, or wall (no flux: the slivers
  // between the rotors outside every chamber polygon, at the seals).
  std::vector<int> label(static_cast<std::size_t>(n * n));
  auto at = [&](int i, int j) -> int& { return label[static_cast<std::size_t>(j * n + i)]; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Vec2 x = centre(i, j);
      int l = wall;
      auto kidney = [&]() {
        for (int p = 0; p < 2; ++p)
          if (kidney_rows[static_cast<std::size_t>(p)].inside(j, x.x)) return p == 0 ? suction : delivery;
        return wall;
      };
      if (norm(x - L.inner_centre) < L.bore_radius_mm || norm(x - L.outer_centre) > L.rim_radius_mm) {
        l = drain;
      } else if (inner_rows.inside(j, x.x)) {
        l = kidney();
        if (l == wall) l = film_inner;
      } else if (!outer_rows.inside(j, x.x)) {
        l = kidney();
        if (l == wall) l = film_outer;
      } else {
        for (int k = 0; k < nc; ++k)
          if (chamber_rows[static_cast<std::size_t>(k)].inside(j, x.x)) l = k;
      }
      at(i, j) = l;
    }
  auto is_film = [](int l) { return l == film_inner || l == film_outer; };

  // Film islands without any boundary value (walled in) carry no flow: drop them.
  std::vector<int> unknown(label.size(), -1);
  {
    std::vector<char> seen(label.size(), 0);
    std::vector<int> stack, component;
    for (int start = 0; start < n * n; ++start) {
      if (!is_film(label[static_cast<std::size_t>(start)]) || seen[static_cast<std::size_t>(start)]) continue;
      bool bounded = false;
      component.clear();
      stack = {start};
      seen[static_cast<std::size_t>(start)] = 1;
      while (!stack.empty()) {
        const int c = stack.back();
        stack.pop_back();
        component.push_back(c);
        const int ci = c % n, cj = c / n;
        for (auto [di, dj] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int ni = ci + di, nj = cj + dj;
          if (ni < 0 || nj < 0 || ni >= n || nj >= n) continue;
          const int m = nj * n + ni, lm = label[static_cast<std::size_t>(m)];
          if (lm >= 0) bounded = true;
          if (is_film(lm) && !seen[static_cast<std::size_t>(m)]) seen[static_cast<std::size_t>(m)] = 1, stack.push_back(m);
        }
      }
      if (!bounded)
        for (int c : component) label[static_cast<std::size_t>(c)] = wall;
    }
  }
  int unknowns = 0;
  for (std::size_t c = 0; c < label.size(); ++c)
    if (is_film(label[c])) unknown[c] = unknowns++;
  const bool ordered = L.elimination_rank && L.elimination_rank->size() == label.size();
  if (ordered) {  // number the unknowns in the given elimination order
    // A cell ranked r sorts at 2 r; one new to this layout right after its earliest ranked
    // neighbour (2 r + 1), or last if it has none; ties go by cell index. A counting sort over
    // these keys, in cell order: the ranks are integers below the cell count.
    const std::vector<int>& rank = *L.elimination_rank;
    const int last = 2 * n * n + 1;
    std::vector<int> key(label.size(), -1), start(static_cast<std::size_t>(last) + 2, 0);
    for (int c = 0; c < n * n; ++c) {
      if (unknown[static_cast<std::size_t>(c)] < 0) continue;
      int k = rank[static_cast<std::size_t>(c)] >= 0 ? 2 * std::min(rank[static_cast<std::size_t>(c)], n * n) : last;
      if (k == last) {
        const int ci = c % n, cj = c / n;
        for (auto [di, dj] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int ni = ci + di, nj = cj + dj;
          if (ni < 0 || nj < 0 || ni >= n || nj >= n) continue;
          if (const int r = rank[static_cast<std::size_t>(nj * n + ni)]; r >= 0)
            k = std::min(k, 2 * std::min(r, n * n) + 1);
        }
      }
      key[static_cast<std::size_t>(c)] = k;
      ++start[static_cast<std::size_t>(k) + 1];
    }
    for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
    for (int c = 0; c < n * n; ++c)
      if (const int k = key[static_cast<std::size_t>(c)]; k >= 0)
        unknown[static_cast<std::size_t>(c)] = start[static_cast<std::size_t>(k)]++;
  }
  if (unknowns == 0)
    throw GeometryError("face film: no rotor material between the bore and the rim carries a film (check the bore and rim "
                        "radii against the rotors)");

  auto velocity = [&](int film, Vec2 x) {  // face velocity per unit shaft speed (mm/rad)
    const Vec2 c = film == film_inner ? L.inner_centre : L.outer_centre;
    const double w = film == film_inner ? L.inner_speed : L.outer_speed;
    return w * Vec2{-(x.y - c.y), x.x - c.x};
  };
  // Distance fraction from film cell a to the boundary towards Dirichlet cell b (Shortley-Weller),
  // from the crossing of the outline that separates them.
  auto fraction = [&](int ia, int ja, int ib, int jb, int film, int region) {
    const Vec2 a = centre(ia, ja), b = centre(ib, jb);
    const bool row = ja == jb;
    std::optional<double> t;
    if (region == drain) {
      const bool bore = norm(b - L.inner_centre) < L.bore_radius_mm;
      t = bore ? circle_crossing(a, b, L.inner_centre, L.bore_radius_mm) : circle_crossing(a, b, L.outer_centre, L.rim_radius_mm);
    } else {
      const Crossings* rows = nullptr;
      const Crossings* cols = nullptr;
      if (region == suction || region == delivery) {
        rows = &kidney_rows[static_cast<std::size_t>(region - suction)], cols = &kidney_cols[static_cast<std::size_t>(region - suction)];
      } else if (film == film_inner) {
        rows = &inner_rows, cols = &inner_cols;
      } else {
        rows = &outer_rows, cols = &outer_cols;
      }
      const auto c = row ? rows->between(ja, a.x, b.x) : cols->between(ia, a.y, b.y);
      if (c) t = std::abs(*c - (row ? a.x : a.y)) / cell;
    }
    return std::clamp(t.value_or(1.0), 0.05, 1.0);
  };

  // Assemble: A phi = rhs, one right-hand side per region plus one for the faces' motion.
  struct Link {
    int cell, region;
    double g;        // conductance h^3/(12 mu) units
    double couette;  // (U . e) / 2 times the face length (mm2 per rad), housing frame
    double sweep;    // what a chamber's moving wall takes away: (U . e) times the face length
  };
  std::vector<Link> boundary;
  // The large buffers are kept per thread and only grow: a stack-up builds thousands of films
  // of nearly the same size, and fresh buffers of a megabyte each can cost their first-touch
  // page faults every time (14 % of a one-thread table build; inside a long stack-up run malloc
  // mostly reuses them anyway).
  thread_local struct {
    std::vector<Eigen::Triplet<double>> triplets;
    std::vector<double> rhs, y;
    // On the upper triangle: in the given order Eigen then factorises A itself instead of a
    // transposed copy of its lower triangle (9 % of a film).
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::NaturalOrdering<int>> in_given_order;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper> by_amd;
  } work;
  const Eigen::Index columns = regions + 2;  // the last column: see below
  std::vector<Eigen::Triplet<double>>& triplets = work.triplets;
  triplets.clear();
  work.rhs.assign(static_cast<std::size_t>(unknowns * columns), 0.0);
  work.y.resize(work.rhs.size());
  Eigen::Map<Eigen::MatrixXd> rhs(work.rhs.data(), unknowns, columns), y(work.y.data(), unknowns, columns);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int la = at(i, j);
      if (!is_film(la)) continue;
      const int a = unknown[static_cast<std::size_t>(j * n + i)];
      if (a < 0) continue;
      double diagonal = 0;
      for (auto [di, dj] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int ib = i + di, jb = j + dj;
        const int lb = (ib < 0 || jb < 0 || ib >= n || jb >= n) ? drain : at(ib, jb);
        if (lb == wall) continue;
        const Vec2 e{static_cast<double>(di), static_cast<double>(dj)};
        const Vec2 face = centre(i, j) + 0.5 * cell * e;
        if (is_film(lb)) {
          const int b = unknown[static_cast<std::size_t>(jb * n + ib)];
          if (b < 0) continue;
          const double u = lb == la ? dot(velocity(la, face), e) : 0.5 * (dot(velocity(la, face), e) + dot(velocity(lb, face), e));
          diagonal += 1;
          if (a < b) triplets.emplace_back(a, b, -1.0);  // the upper triangle: all the factorisation reads
          rhs(a, regions) -= 0.5 * u * cell;
          continue;
        }
        const double g = 1 / fraction(i, j, ib, jb, la, lb);
        const double u = dot(velocity(la, face), e);  // U_x is constant along a row, U_y along a column
        diagonal += g;
        rhs(a, lb) += g;
        rhs(a, regions) -= 0.5 * u * cell;
        boundary.push_back({a, lb, g, 0.5 * u * cell, lb < nc ? u * cell : 0.0});
      }
      triplets.emplace_back(a, a, diagonal);
    }
  Eigen::SparseMatrix<double> A(unknowns, unknowns);
  A.setFromTriplets(triplets.begin(), triplets.end());
  // Everything wanted is a product b^T A^-1 c of the right-hand sides and the cells' indicator:
  // a region's inflow for unit pressure on region m is the sum of its links' g phi_m, and
  // rhs_r holds exactly those g, so it is rhs_r^T A^-1 rhs_m; the force on the face is the
  // indicator's. With P A P^T = L D L^T these are Y^T D^-1 Y with Y = L^-1 P [rhs | 1]: the
  // forward substitution only, never the pressure fields themselves.
  rhs.col(regions + 1).setOnes();
  const int ones = regions + 1;
  Eigen::MatrixXd gram;
  FaceNetwork net;
  net.elimination_rank.assign(label.size(), -1);
  auto project = [&](auto& solver) {
    solver.compute(A);
    // A is a nonsingular M-matrix (every film island touches a boundary value), so D > 0.
    if (solver.info() != Eigen::Success || !(solver.vectorD().minCoeff() > 0))
      throw GeometryError("face film: the finite-volume matrix could not be factorised");
    if (solver.permutationP().size() > 0)
      y.noalias() = solver.permutationP() * rhs;
    else
      y = rhs;
    solver.matrixL().solveInPlace(y);
    y.array().colwise() *= solver.vectorD().array().rsqrt();  // Y^T D^-1 Y as Z^T Z
    gram.noalias() = y.transpose() * y;
  };
  if (ordered) {
    project(work.in_given_order);
    for (std::size_t c = 0; c < label.size(); ++c) net.elimination_rank[c] = unknown[c];
  } else {
    project(work.by_amd);
    // P A P^-1 is factorised: unknown u is eliminated P(u)-th.
    const auto& P = work.by_amd.permutationP().indices();
    for (std::size_t c = 0; c < label.size(); ++c)
      if (unknown[c] >= 0) net.elimination_rank[c] = P(unknown[c]);
  }

  net.regions = regions;
  net.cell_mm = cell;
  net.film_cells = unknowns;
  net.conductance.assign(static_cast<std::size_t>(regions * regions), 0.0);
  net.couette_mm2.assign(static_cast<std::size_t>(regions), 0.0);
  net.force_mm2.assign(static_cast<std::size_t>(regions), 0.0);
  for (const Link& l : boundary) net.couette_mm2[static_cast<std::size_t>(l.region)] += l.couette - l.sweep;
  for (int r = 0; r < regions; ++r) {
    net.couette_mm2[static_cast<std::size_t>(r)] += gram(r, regions);
    for (int m = 0; m < regions; ++m)
      if (r != m) net.conductance[static_cast<std::size_t>(r * regions + m)] = 0.5 * (gram(r, m) + gram(m, r));
  }
  const double area = cell * cell;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int l = at(i, j);
      const Vec2 x = centre(i, j);
      const bool on_rotor = norm(x - L.inner_centre) >= L.bore_radius_mm && norm(x - L.outer_centre) <= L.rim_radius_mm &&
                            (inner_rows.inside(j, x.x) || !outer_rows.inside(j, x.x));
      if ((l == suction || l == delivery) && on_rotor) net.force_mm2[static_cast<std::size_t>(l)] += area;
      if (!is_film(l) || unknown[static_cast<std::size_t>(j * n + i)] < 0) continue;
      net.film_area_mm2 += area;
      (l == film_inner ? net.drag_inner_mm4 : net.drag_outer_mm4) +=
          norm2(x - (l == film_inner ? L.inner_centre : L.outer_centre)) * area;
    }
  for (int m = 0; m < regions; ++m) net.force_mm2[static_cast<std::size_t>(m)] += gram(ones, m) * area;
  net.couette_force_mm4 = gram(ones, regions) * area;
  return net;
}

}  // namespace gerosim::geometry
