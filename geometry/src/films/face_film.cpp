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

constexpr int film_inner = -1, film_outer = -2, wall = -3;  // cell labels besides region indices
bool is_film(int l) { return l == film_inner || l == film_outer; }
constexpr std::pair<int, int> neighbours[] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};

// A link of a film cell to a Dirichlet region (a chamber, a kidney, the drain).
struct Link {
  int cell, region;
  double g;        // conductance h^3/(12 mu) units
  double couette;  // (U . e) / 2 times the face length (mm2 per rad), housing frame
  double sweep;    // what a chamber's moving wall takes away: (U . e) times the face length
};

// The large buffers are kept per thread and only grow: a stack-up builds thousands of films of
// nearly the same size, and fresh buffers of a megabyte each can cost their first-touch page
// faults every time (14 % of a one-thread table build; inside a long stack-up run malloc mostly
// reuses them anyway).
struct FilmWork {
  std::vector<Eigen::Triplet<double>> triplets;
  std::vector<double> rhs, y;
  // On the upper triangle: in the given order Eigen then factorises A itself instead of a
  // transposed copy of its lower triangle (9 % of a film).
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::NaturalOrdering<int>> in_given_order;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper> by_amd;
};

// One face's film on a Cartesian grid: cells labelled by what lies there, the film cells'
// unknowns, the finite-volume system, and the network reduced from it.
class FilmGrid {
public:
  explicit FilmGrid(const FaceLayout& layout);
  FaceNetwork solve();

private:
  Vec2 centre(int i, int j) const { return origin_ + Vec2{(i + 0.5) * cell_, (j + 0.5) * cell_}; }
  int& at(int i, int j) { return label_[static_cast<std::size_t>(j * n_ + i)]; }
  void label_cells();
  void drop_walled_islands();
  void number_unknowns();
  void number_in_given_order();
  Vec2 velocity(int film, Vec2 x) const;
  double fraction(int ia, int ja, int ib, int jb, int film, int region) const;
  Eigen::SparseMatrix<double> assemble(FilmWork& work, Eigen::Map<Eigen::MatrixXd>& rhs);
  void add_results(const Eigen::MatrixXd& gram, FaceNetwork& net);

  const FaceLayout& L;
  const int nc_, suction_, delivery_, drain_, regions_;
  const int n_;
  const double cell_;
  const Vec2 origin_;
  const Crossings inner_rows_, inner_cols_, outer_rows_, outer_cols_;
  std::vector<Crossings> kidney_rows_, kidney_cols_, chamber_rows_;
  std::vector<int> label_, unknown_;
  int unknowns_ = 0;
  bool ordered_ = false;
  std::vector<Link> boundary_;
};

FilmGrid::FilmGrid(const FaceLayout& layout)
    : L(layout), nc_(static_cast<int>(layout.chambers.size())), suction_(nc_), delivery_(nc_ + 1), drain_(nc_ + 2),
      regions_(nc_ + 3), n_(layout.cells_across + 2), cell_(2 * layout.rim_radius_mm / layout.cells_across),
      origin_(layout.outer_centre - Vec2{0.5 * n_ * cell_, 0.5 * n_ * cell_}),
      inner_rows_(layout.inner_outline, true, origin_.y, cell_, n_), inner_cols_(layout.inner_outline, false, origin_.x, cell_, n_),
      outer_rows_(layout.outer_outline, true, origin_.y, cell_, n_), outer_cols_(layout.outer_outline, false, origin_.x, cell_, n_) {
  for (std::size_t p = 0; p < 2; ++p) {
    const std::vector<Vec2> none;
    const auto& poly = p < L.kidneys.size() ? L.kidneys[p] : none;
    kidney_rows_.emplace_back(poly, true, origin_.y, cell_, n_);
    kidney_cols_.emplace_back(poly, false, origin_.x, cell_, n_);
  }
  for (const auto& c : L.chambers) chamber_rows_.emplace_back(c, true, origin_.y, cell_, n_);
}

// Labels: a region index (Dirichlet), film of either rotor, or wall (no flux: the slivers
// between the rotors outside every chamber polygon, at the seals).
void FilmGrid::label_cells() {
  label_.assign(static_cast<std::size_t>(n_ * n_), 0);
  for (int j = 0; j < n_; ++j)
    for (int i = 0; i < n_; ++i) {
      const Vec2 x = centre(i, j);
      int l = wall;
      auto kidney = [&]() {
        for (int p = 0; p < 2; ++p)
          if (kidney_rows_[static_cast<std::size_t>(p)].inside(j, x.x)) return p == 0 ? suction_ : delivery_;
        return wall;
      };
      if (norm(x - L.inner_centre) < L.bore_radius_mm || norm(x - L.outer_centre) > L.rim_radius_mm) {
        l = drain_;
      } else if (inner_rows_.inside(j, x.x)) {
        l = kidney();
        if (l == wall) l = film_inner;
      } else if (!outer_rows_.inside(j, x.x)) {
        l = kidney();
        if (l == wall) l = film_outer;
      } else {
        for (int k = 0; k < nc_; ++k)
          if (chamber_rows_[static_cast<std::size_t>(k)].inside(j, x.x)) l = k;
      }
      at(i, j) = l;
    }
}

// Film islands without any boundary value (walled in) carry no flow: they become wall.
void FilmGrid::drop_walled_islands() {
  std::vector<char> seen(label_.size(), 0);
  std::vector<int> stack, component;
  for (int start = 0; start < n_ * n_; ++start) {
    if (!is_film(label_[static_cast<std::size_t>(start)]) || seen[static_cast<std::size_t>(start)]) continue;
    bool bounded = false;
    component.clear();
    stack = {start};
    seen[static_cast<std::size_t>(start)] = 1;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      component.push_back(c);
      const int ci = c % n_, cj = c / n_;
      for (auto [di, dj] : neighbours) {
        const int ni = ci + di, nj = cj + dj;
        if (ni < 0 || nj < 0 || ni >= n_ || nj >= n_) continue;
        const int m = nj * n_ + ni, lm = label_[static_cast<std::size_t>(m)];
        if (lm >= 0) bounded = true;
        if (is_film(lm) && !seen[static_cast<std::size_t>(m)]) seen[static_cast<std::size_t>(m)] = 1, stack.push_back(m);
      }
    }
    if (!bounded)
      for (int c : component) label_[static_cast<std::size_t>(c)] = wall;
  }
}

void FilmGrid::number_unknowns() {
  unknown_.assign(label_.size(), -1);
  for (std::size_t c = 0; c < label_.size(); ++c)
    if (is_film(label_[c])) unknown_[c] = unknowns_++;
  ordered_ = L.elimination_rank && L.elimination_rank->size() == label_.size();
  if (ordered_) number_in_given_order();
  if (unknowns_ == 0)
    throw GeometryError("face film: no rotor material between the bore and the rim carries a film (check the bore and rim "
                        "radii against the rotors)");
}

// A cell ranked r sorts at 2 r; one new to this layout right after its earliest ranked
// neighbour (2 r + 1), or last if it has none; ties go by cell index. A counting sort over these
// keys, in cell order: the ranks are integers below the cell count.
void FilmGrid::number_in_given_order() {
  const std::vector<int>& rank = *L.elimination_rank;
  const int cells = n_ * n_, last = 2 * cells + 1;
  std::vector<int> key(label_.size(), -1), start(static_cast<std::size_t>(last) + 2, 0);
  for (int c = 0; c < cells; ++c) {
    if (unknown_[static_cast<std::size_t>(c)] < 0) continue;
    int k = rank[static_cast<std::size_t>(c)] >= 0 ? 2 * std::min(rank[static_cast<std::size_t>(c)], cells) : last;
    if (k == last) {
      const int ci = c % n_, cj = c / n_;
      for (auto [di, dj] : neighbours) {
        const int ni = ci + di, nj = cj + dj;
        if (ni < 0 || nj < 0 || ni >= n_ || nj >= n_) continue;
        if (const int r = rank[static_cast<std::size_t>(nj * n_ + ni)]; r >= 0) k = std::min(k, 2 * std::min(r, cells) + 1);
      }
    }
    key[static_cast<std::size_t>(c)] = k;
    ++start[static_cast<std::size_t>(k) + 1];
  }
  for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  for (int c = 0; c < cells; ++c)
    if (const int k = key[static_cast<std::size_t>(c)]; k >= 0) unknown_[static_cast<std::size_t>(c)] = start[static_cast<std::size_t>(k)]++;
}

Vec2 FilmGrid::velocity(int film, Vec2 x) const {  // face velocity per unit shaft speed (mm/rad)
  const Vec2 c = film == film_inner ? L.inner_centre : L.outer_centre;
  const double w = film == film_inner ? L.inner_speed : L.outer_speed;
  return w * Vec2{-(x.y - c.y), x.x - c.x};
}

// Distance fraction from film cell a to the boundary towards Dirichlet cell b (Shortley-Weller),
// from the crossing of the outline that separates them.
double FilmGrid::fraction(int ia, int ja, int ib, int jb, int film, int region) const {
  const Vec2 a = centre(ia, ja), b = centre(ib, jb);
  const bool row = ja == jb;
  std::optional<double> t;
  if (region == drain_) {
    const bool bore = norm(b - L.inner_centre) < L.bore_radius_mm;
    t = bore ? circle_crossing(a, b, L.inner_centre, L.bore_radius_mm) : circle_crossing(a, b, L.outer_centre, L.rim_radius_mm);
  } else {
    const Crossings* rows = nullptr;
    const Crossings* cols = nullptr;
    if (region == suction_ || region == delivery_) {
      rows = &kidney_rows_[static_cast<std::size_t>(region - suction_)], cols = &kidney_cols_[static_cast<std::size_t>(region - suction_)];
    } else if (film == film_inner) {
      rows = &inner_rows_, cols = &inner_cols_;
    } else {
      rows = &outer_rows_, cols = &outer_cols_;
    }
    const auto c = row ? rows->between(ja, a.x, b.x) : cols->between(ia, a.y, b.y);
    if (c) t = std::abs(*c - (row ? a.x : a.y)) / cell_;
  }
  return std::clamp(t.value_or(1.0), 0.05, 1.0);
}

// A phi = rhs, one right-hand side per region plus one for the faces' motion; the links to the
// regions go to boundary_.
Eigen::SparseMatrix<double> FilmGrid::assemble(FilmWork& work, Eigen::Map<Eigen::MatrixXd>& rhs) {
  std::vector<Eigen::Triplet<double>>& triplets = work.triplets;
  triplets.clear();
  for (int j = 0; j < n_; ++j)
    for (int i = 0; i < n_; ++i) {
      const int la = at(i, j);
      if (!is_film(la)) continue;
      const int a = unknown_[static_cast<std::size_t>(j * n_ + i)];
      if (a < 0) continue;
      double diagonal = 0;
      for (auto [di, dj] : neighbours) {
        const int ib = i + di, jb = j + dj;
        const int lb = (ib < 0 || jb < 0 || ib >= n_ || jb >= n_) ? drain_ : at(ib, jb);
        if (lb == wall) continue;
        const Vec2 e{static_cast<double>(di), static_cast<double>(dj)};
        const Vec2 face = centre(i, j) + 0.5 * cell_ * e;
        if (is_film(lb)) {
          const int b = unknown_[static_cast<std::size_t>(jb * n_ + ib)];
          if (b < 0) continue;
          const double u = lb == la ? dot(velocity(la, face), e) : 0.5 * (dot(velocity(la, face), e) + dot(velocity(lb, face), e));
          diagonal += 1;
          if (a < b) triplets.emplace_back(a, b, -1.0);  // the upper triangle: all the factorisation reads
          rhs(a, regions_) -= 0.5 * u * cell_;
          continue;
        }
        const double g = 1 / fraction(i, j, ib, jb, la, lb);
        const double u = dot(velocity(la, face), e);  // U_x is constant along a row, U_y along a column
        diagonal += g;
        rhs(a, lb) += g;
        rhs(a, regions_) -= 0.5 * u * cell_;
        boundary_.push_back({a, lb, g, 0.5 * u * cell_, lb < nc_ ? u * cell_ : 0.0});
      }
      triplets.emplace_back(a, a, diagonal);
    }
  Eigen::SparseMatrix<double> A(unknowns_, unknowns_);
  A.setFromTriplets(triplets.begin(), triplets.end());
  return A;
}

// Everything wanted is a product b^T A^-1 c of the right-hand sides and the cells' indicator: a
// region's inflow for unit pressure on region m is the sum of its links' g phi_m, and rhs_r holds
// exactly those g, so it is rhs_r^T A^-1 rhs_m; the force on the face is the indicator's. With
// P A P^T = L D L^T these are Y^T D^-1 Y with Y = L^-1 P [rhs | 1]: the forward substitution
// only, never the pressure fields themselves.
template <class Solver>
Eigen::MatrixXd gram_matrix(Solver& solver, const Eigen::SparseMatrix<double>& A, const Eigen::Map<Eigen::MatrixXd>& rhs,
                            Eigen::Map<Eigen::MatrixXd>& y) {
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
  Eigen::MatrixXd gram;
  gram.noalias() = y.transpose() * y;
  return gram;
}

FaceNetwork FilmGrid::solve() {
  label_cells();
  drop_walled_islands();
  number_unknowns();
  thread_local FilmWork work;
  const Eigen::Index columns = regions_ + 2;  // the regions, the faces' motion, the indicator
  work.rhs.assign(static_cast<std::size_t>(unknowns_ * columns), 0.0);
  work.y.resize(work.rhs.size());
  Eigen::Map<Eigen::MatrixXd> rhs(work.rhs.data(), unknowns_, columns), y(work.y.data(), unknowns_, columns);
  const Eigen::SparseMatrix<double> A = assemble(work, rhs);
  rhs.col(regions_ + 1).setOnes();
  FaceNetwork net;
  net.elimination_rank.assign(label_.size(), -1);
  Eigen::MatrixXd gram;
  if (ordered_) {
    gram = gram_matrix(work.in_given_order, A, rhs, y);
    for (std::size_t c = 0; c < label_.size(); ++c) net.elimination_rank[c] = unknown_[c];
  } else {
    gram = gram_matrix(work.by_amd, A, rhs, y);
    // P A P^-1 is factorised: unknown u is eliminated P(u)-th.
    const auto& P = work.by_amd.permutationP().indices();
    for (std::size_t c = 0; c < label_.size(); ++c)
      if (unknown_[c] >= 0) net.elimination_rank[c] = P(unknown_[c]);
  }
  add_results(gram, net);
  return net;
}

// The network: conductances between regions, Couette flows, pressure forces, the film's area and
// drag moments.
void FilmGrid::add_results(const Eigen::MatrixXd& gram, FaceNetwork& net) {
  const int regions = regions_, ones = regions_ + 1;
  net.regions = regions;
  net.cell_mm = cell_;
  net.film_cells = unknowns_;
  net.conductance.assign(static_cast<std::size_t>(regions * regions), 0.0);
  net.couette_mm2.assign(static_cast<std::size_t>(regions), 0.0);
  net.force_mm2.assign(static_cast<std::size_t>(regions), 0.0);
  for (const Link& l : boundary_) net.couette_mm2[static_cast<std::size_t>(l.region)] += l.couette - l.sweep;
  for (int r = 0; r < regions; ++r) {
    net.couette_mm2[static_cast<std::size_t>(r)] += gram(r, regions);
    for (int m = 0; m < regions; ++m)
      if (r != m) net.conductance[static_cast<std::size_t>(r * regions + m)] = 0.5 * (gram(r, m) + gram(m, r));
  }
  const double area = cell_ * cell_;
  for (int j = 0; j < n_; ++j)
    for (int i = 0; i < n_; ++i) {
      const int l = at(i, j);
      const Vec2 x = centre(i, j);
      const bool on_rotor = norm(x - L.inner_centre) >= L.bore_radius_mm && norm(x - L.outer_centre) <= L.rim_radius_mm &&
                            (inner_rows_.inside(j, x.x) || !outer_rows_.inside(j, x.x));
      if ((l == suction_ || l == delivery_) && on_rotor) net.force_mm2[static_cast<std::size_t>(l)] += area;
      if (!is_film(l) || unknown_[static_cast<std::size_t>(j * n_ + i)] < 0) continue;
      net.film_area_mm2 += area;
      (l == film_inner ? net.drag_inner_mm4 : net.drag_outer_mm4) += norm2(x - (l == film_inner ? L.inner_centre : L.outer_centre)) * area;
    }
  for (int m = 0; m < regions; ++m) net.force_mm2[static_cast<std::size_t>(m)] += gram(ones, m) * area;
  net.couette_force_mm4 = gram(ones, regions) * area;
}

}  // namespace

FaceNetwork solve_face_film(const FaceLayout& L) {
  if (L.cells_across < 16) throw InputError(fmt::format("face film cells_across = {} is too few: use at least 16", L.cells_across));
  if (!(L.rim_radius_mm > 0) || !(L.bore_radius_mm >= 0))
    throw InputError(fmt::format("face film: rim radius {} mm and bore radius {} mm must be > 0 and >= 0", L.rim_radius_mm,
                                 L.bore_radius_mm));
  return FilmGrid(L).solve();
}

}  // namespace gerosim::geometry
