#include "gerosim/solver/journal_bearing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <vector>

#include "gerosim/core/atomic_file.hpp"
#include "gerosim/core/error.hpp"
#include "gerosim/core/sha256.hpp"
#include "gerosim/core/roots.hpp"
#include "interpolation.hpp"

namespace gerosim::solver {

namespace {

constexpr double pi = 3.14159265358979323846;

Vec rotate(const Vec& v, double a) { return {std::cos(a) * v[0] - std::sin(a) * v[1], std::sin(a) * v[0] + std::cos(a) * v[1]}; }
double norm(const Vec& v) { return std::hypot(v[0], v[1]); }
double wrap(double a) { return a - 2 * pi * std::floor((a + pi) / (2 * pi)); }  // to [-pi, pi)

// Grid of the dimensionless film: theta (periodic, from the line of centres) x zeta in [0, 1]
// (the half film; zeta = 0 is the mid-plane, zeta = 1 the edge at ambient pressure).
constexpr int theta_nodes = 96, zeta_nodes = 9;

// Dimensionless squeeze film: d/dtheta(H^3 dP/dtheta) + (D/L)^2 d/dzeta(H^3 dP/dzeta) = -cos(theta - beta),
// H = 1 - eps cos(theta), P >= 0, solved by projected SOR. Returns the force integral
// f = int int P n dtheta dzeta over the whole film (zeta in [-1, 1]), n = (cos theta, sin theta).
// `p` warm-starts the iteration and receives the solution.
Vec squeeze_integral(double length_over_diameter, double eps, double beta, std::vector<double>& p) {
  const int m = theta_nodes, n = zeta_nodes;
  const double dt = 2 * pi / m, dz = 1.0 / (n - 1);
  const double lambda = 1.0 / (length_over_diameter * length_over_diameter);
  p.resize(static_cast<std::size_t>(m * n), 0.0);
  std::vector<double> a_east(m), a_west(m), a_axial(m), rhs(m);
  for (int i = 0; i < m; ++i) {
    const double t = i * dt;
    auto h3 = [&](double x) { return std::pow(1 - eps * std::cos(x), 3); };
    a_east[i] = h3(t + 0.5 * dt) / (dt * dt);
    a_west[i] = h3(t - 0.5 * dt) / (dt * dt);
    a_axial[i] = lambda * h3(t) / (dz * dz);
    rhs[i] = -std::cos(t - beta);
  }
  const double omega = 1.85;
  double scale = 1e-30;
  for (int sweep = 0; sweep < 20000; ++sweep) {
    double change = 0;
    for (int j = 0; j < n - 1; ++j) {  // the edge row j = n - 1 stays at zero pressure
      for (int i = 0; i < m; ++i) {
        const int east = (i + 1) % m, west = (i + m - 1) % m;
        double& here = p[static_cast<std::size_t>(j * m + i)];
        const double up = p[static_cast<std::size_t>((j + 1) * m + i)];
        const double down = j == 0 ? up : p[static_cast<std::size_t>((j - 1) * m + i)];  // symmetric mid-plane
        const double diagonal = a_east[i] + a_west[i] + 2 * a_axial[i];
        const double gauss_seidel = (a_east[i] * p[static_cast<std::size_t>(j * m + east)] +
                                     a_west[i] * p[static_cast<std::size_t>(j * m + west)] + a_axial[i] * (up + down) -
                                     rhs[i]) / diagonal;
        const double updated = std::max(0.0, here + omega * (gauss_seidel - here));  // cavitation: P >= 0
        change = std::max(change, std::abs(updated - here));
        here = updated;
        scale = std::max(scale, here);
      }
    }
    if (change < 1e-8 * scale && sweep > 10) break;
  }
  Vec f{0, 0};
  for (int j = 0; j < n; ++j) {
    const double weight = (j == 0 || j == n - 1 ? 0.5 : 1.0) * dz * 2;  // trapezoid, both halves
    for (int i = 0; i < m; ++i) {
      const double value = p[static_cast<std::size_t>(j * m + i)] * weight * dt;
      f[0] += value * std::cos(i * dt), f[1] += value * std::sin(i * dt);
    }
  }
  return f;
}

}  // namespace

struct JournalBearing::Table {
  double length_over_diameter = 0;
  std::vector<double> eps;     // rows
  int betas = 72;              // columns, uniform over [0, 2 pi)
  std::vector<Vec> f;          // [row * betas + column]

  // f at (eps, beta): Catmull-Rom in eps, periodic Catmull-Rom in beta.
  Vec at(double e, double beta) const { return at(axis_weights(eps, e), beta).first; }
  // The same with eps's weights given (they stay while beta is searched), and df / dbeta.
  std::pair<Vec, Vec> at(const AxisWeights& weights, double beta) const {
    const int first = weights.first;
    const double* w = weights.w;
    const double x = wrap(beta) < 0 ? wrap(beta) + 2 * pi : wrap(beta);
    const double step = 2 * pi / betas, u = x / step;
    const int j = static_cast<int>(std::floor(u)) % betas;
    const double s = u - std::floor(u);
    const double wb[4] = {(-s + 2 * s * s - s * s * s) / 2, (2 - 5 * s * s + 3 * s * s * s) / 2,
                          (s + 4 * s * s - 3 * s * s * s) / 2, (-s * s + s * s * s) / 2};
    const double dwb[4] = {(-1 + 4 * s - 3 * s * s) / (2 * step), (-10 * s + 9 * s * s) / (2 * step),
                           (1 + 8 * s - 9 * s * s) / (2 * step), (-2 * s + 3 * s * s) / (2 * step)};
    Vec out{0, 0}, slope{0, 0};
    for (int a = 0; a < 4; ++a) {
      const int row = std::clamp(first + a, 0, static_cast<int>(eps.size()) - 1);
      if (w[a] == 0) continue;
      for (int b = 0; b < 4; ++b) {
        const Vec& v = f[static_cast<std::size_t>(row * betas + (j - 1 + b + betas) % betas)];
        out[0] += w[a] * wb[b] * v[0], out[1] += w[a] * wb[b] * v[1];
        slope[0] += w[a] * dwb[b] * v[0], slope[1] += w[a] * dwb[b] * v[1];
      }
    }
    return {out, slope};
  }
};

namespace {

// The squeeze tables outlive the process in a cache folder: $GEROSIM_CACHE_DIR, else
// $XDG_CACHE_HOME/gerosim, else ~/.cache/gerosim (none: no file cache). A file holds one L/D's
// table after a text header naming the method and grids, and ends with the SHA-256 of all that
// precedes it: a file of another version, grid or L/D, a truncated or altered one, is not used
// (it is computed afresh and the file rewritten, atomically). GEROSIM_CACHE_DIR="" turns it off.
// Change the method text whenever squeeze_integral's numerics change: old files are then ignored.
const std::string squeeze_method = fmt::format("gerosim squeeze table 1: FD Reynolds {} x {} half-width, PSOR 1e-8, Swift-Stieber",
                                               theta_nodes, zeta_nodes);

std::filesystem::path cache_folder() {
  if (const char* dir = std::getenv("GEROSIM_CACHE_DIR")) return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::filesystem::path(xdg) / "gerosim";
  if (const char* home = std::getenv("HOME"); home && *home) return std::filesystem::path(home) / ".cache" / "gerosim";
  return {};
}

std::string table_header(const JournalBearing::Table& t) {
  std::string eps;
  for (double e : t.eps) eps += fmt::format(" {:.17g}", e);
  return fmt::format("{}\nL/D {:.17g}\nbetas {}\neps{}\n", squeeze_method, t.length_over_diameter, t.betas, eps);
}

std::string table_body(const JournalBearing::Table& t) {
  std::string body = table_header(t);
  for (const Vec& v : t.f) body += fmt::format("{:.17g} {:.17g}\n", v[0], v[1]);
  return body;
}

// The cached values if `path` holds exactly this table's header and an intact digest.
bool read_cached(const std::filesystem::path& path, JournalBearing::Table& t) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  const std::size_t expected_max = table_header(t).size() + t.f.size() * 60 + 80;
  if (ec || size > expected_max) return false;  // never read more than such a table can be
  std::ifstream in(path, std::ios::binary);
  std::string text(static_cast<std::size_t>(size), '\0');
  if (!in.read(text.data(), static_cast<std::streamsize>(size))) return false;
  const std::size_t digest_at = text.rfind("sha256 ");
  if (digest_at == std::string::npos) return false;
  const std::string body = text.substr(0, digest_at);
  if (text.substr(digest_at) != "sha256 " + sha256_text(body) + "\n") return false;
  const std::string header = table_header(t);
  if (body.compare(0, header.size(), header) != 0) return false;
  std::size_t at = header.size();
  for (Vec& v : t.f) {
    char* end = nullptr;
    v[0] = std::strtod(body.c_str() + at, &end);
    v[1] = std::strtod(end, &end);
    if (!end || *end != '\n' || !std::isfinite(v[0]) || !std::isfinite(v[1])) return false;
    at = static_cast<std::size_t>(end - body.c_str()) + 1;
  }
  return at == body.size();
}

std::shared_ptr<const JournalBearing::Table> table_for(double length_over_diameter) {
  static std::mutex mutex;
  static std::map<double, std::shared_ptr<const JournalBearing::Table>> cache;
  std::lock_guard lock(mutex);
  auto& slot = cache[length_over_diameter];
  if (slot) return slot;
  auto t = std::make_shared<JournalBearing::Table>();
  t->length_over_diameter = length_over_diameter;
  for (int i = 0; i <= 16; ++i) t->eps.push_back(0.05 * i);
  for (double e : {0.84, 0.87, 0.9, 0.92, 0.94, 0.95}) t->eps.push_back(e);
  t->f.resize(t->eps.size() * static_cast<std::size_t>(t->betas));
  const std::filesystem::path folder = cache_folder();
  const std::filesystem::path file =
      folder.empty() ? folder : folder / fmt::format("bearing-squeeze-{}.txt", sha256_text(table_header(*t)).substr(0, 16));
  if (!file.empty() && read_cached(file, *t)) {
    slot = t;
    return slot;
  }
  std::vector<double> p;
  const std::size_t columns = static_cast<std::size_t>(t->betas);
  for (std::size_t r = 0; r < t->eps.size(); ++r) {
    p.clear();  // each row warm-starts along beta
    // The film is symmetric about the line of centres: the squeeze at -beta mirrors the one at
    // beta, f(-beta) = (f_x, -f_y)(beta). Half the columns are solved, half mirrored.
    for (std::size_t c = 0; c <= columns / 2; ++c)
      t->f[r * columns + c] = squeeze_integral(length_over_diameter, t->eps[r], 2 * pi * static_cast<double>(c) / t->betas, p);
    for (std::size_t c = columns / 2 + 1; c < columns; ++c) {
      const Vec& mirror = t->f[r * columns + (columns - c)];
      t->f[r * columns + c] = {mirror[0], -mirror[1]};
    }
  }
  if (!file.empty()) {
    try {  // a cache that cannot be written costs time, never a result
      std::filesystem::create_directories(folder);
      const std::string body = table_body(*t);
      write_file_atomically(file, body + "sha256 " + sha256_text(body) + "\n");
    } catch (const std::exception&) {
    }
  }
  slot = t;
  return slot;
}

}  // namespace

void SurfaceParameters::check() const {
  if (!(roughness_m >= 0 && roughness_m <= 1e-4))
    throw InputError(fmt::format("surfaces: roughness {} µm: expected 0 (smooth, no asperity contact) to 100 µm", roughness_m * 1e6));
  if (!(boundary_friction >= 0 && boundary_friction <= 1))
    throw InputError(fmt::format("surfaces: boundary_friction = {}: expected a friction coefficient from 0 to 1", boundary_friction));
  if (!(composite_modulus_Pa > 0 && composite_modulus_Pa <= 1e13))
    throw InputError(fmt::format("surfaces: composite modulus {} GPa: expected above 0 and at most 10000 GPa", composite_modulus_Pa * 1e-9));
  if (!(asperity_density_radius_roughness > 0 && asperity_density_radius_roughness < 1) ||
      !(roughness_over_asperity_radius > 0 && roughness_over_asperity_radius < 1))
    throw InputError(fmt::format("surfaces: eta beta sigma = {} and sigma / beta = {}: expected each between 0 and 1",
                                 asperity_density_radius_roughness, roughness_over_asperity_radius));
}

double SurfaceParameters::asperity_pressure_Pa(double film_m) const {
  if (!(roughness_m > 0)) return 0;
  const double H = std::max(0.0, film_m / roughness_m);
  if (H >= 4) return 0;
  const double ebs = asperity_density_radius_roughness;
  const double K = 16 * std::sqrt(2.0) / 15 * pi * ebs * ebs * std::sqrt(roughness_over_asperity_radius);
  return K * composite_modulus_Pa * 4.4086e-5 * std::pow(4 - H, 6.804);
}

void BearingParameters::check() const {
  surfaces.check();
  if (!(radius_m > 0) || !(width_m > 0) || !(clearance_m > 0))
    throw InputError(fmt::format("journal bearing: radius {} m, width {} m and clearance {} m must all be > 0", radius_m,
                                 width_m, clearance_m));
  if (clearance_m > 0.05 * radius_m)
    throw InputError(fmt::format("journal bearing: clearance {} µm is not small against the radius {} mm (film theory needs c << R)",
                                 clearance_m * 1e6, radius_m * 1e3));
  const double ld = width_m / (2 * radius_m);
  if (ld < 0.05 || ld > 2)
    throw InputError(fmt::format("journal bearing: length / diameter = {:.3g} is outside 0.05 .. 2", ld));
}

JournalBearing::JournalBearing(const BearingParameters& parameters) : p_(parameters) {
  p_.check();
  film_geometry_ = 6 * std::pow(p_.radius_m, 3) * p_.width_m / std::pow(p_.clearance_m, 3);
  // Rounded so that bearings of nearly the same shape share one table.
  const double ld = std::round(p_.width_m / (2 * p_.radius_m) * 1e6) / 1e6;
  table_ = table_for(ld);
}
JournalBearing::~JournalBearing() = default;
JournalBearing::JournalBearing(JournalBearing&&) noexcept = default;

double JournalBearing::max_eccentricity_ratio() const { return table_->eps.back(); }

double JournalBearing::film_eccentricity(double eps) const {
  // Below one roughness (lambda < 1, boundary lubrication) the asperities, not the film, carry
  // more load: the film's force stays at what it is there.
  // Smooth surfaces (no roughness given): the film within its table only, as before mixed
  // lubrication was modelled; the short-bearing growth beyond it would carry any load at a film of
  // nanometres.
  const double sigma = p_.surfaces.roughness_m;
  return sigma > 0 ? std::min({eps, 0.999, 1 - sigma / p_.clearance_m}) : std::min(eps, max_eccentricity_ratio());
}

double JournalBearing::table_eccentricity(double eps) const { return std::min(film_eccentricity(eps), max_eccentricity_ratio()); }

double JournalBearing::contact_eccentricity_ratio() const {
  const double sigma = p_.surfaces.roughness_m;
  return sigma > 0 ? 1 + 4 * sigma / p_.clearance_m : max_eccentricity_ratio();
}

double JournalBearing::film_growth(double eps) const {
  const double last = max_eccentricity_ratio(), x = film_eccentricity(eps);
  if (x <= last) return 1;
  auto ocvirk = [](double y) { return y * std::sqrt(16 * y * y + pi * pi * (1 - y * y)) / std::pow(1 - y * y, 2); };
  return ocvirk(x) / ocvirk(last);
}

double JournalBearing::contact_load(double eps) const {
  const double sigma = p_.surfaces.roughness_m, c = p_.clearance_m;
  // Asperities touch only where h = c (1 - eps cos theta) < 4 sigma (theta from the line of
  // centres): nothing to integrate while the closest film is thicker (every call of a run in
  // full film), else the zone |theta| < theta_z, by Simpson's rule on 256 intervals (the
  // integrand vanishes smoothly, as (4 - H)^6.8, at the zone's ends).
  if (!(sigma > 0) || c * (1 - eps) >= 4 * sigma) return 0;
  const double edge = (1 - 4 * sigma / c) / eps;
  const double zone = edge <= -1 ? pi : std::acos(edge);
  const int n = 256;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const double theta = -zone + 2 * zone * i / n;
    const double f = p_.surfaces.asperity_pressure_Pa(c * (1 - eps * std::cos(theta))) * std::cos(theta);
    sum += f * (i == 0 || i == n ? 1 : i % 2 ? 4 : 2);
  }
  return sum * (2 * zone / n) / 3 * p_.radius_m * p_.width_m;
}

Vec JournalBearing::contact_force(const Vec& e) const {
  const double distance = norm(e);
  if (distance == 0) return {0, 0};
  const double load = contact_load(std::min(distance / p_.clearance_m, contact_eccentricity_ratio()));
  return {-load * e[0] / distance, -load * e[1] / distance};
}

double JournalBearing::film_constant(double mu) const { return mu * film_geometry_; }

Vec JournalBearing::squeeze_force(const Vec& e, const Vec& v_squeeze, double mu) const {
  const double eps = norm(e) / p_.clearance_m, theta_e = norm(e) > 0 ? std::atan2(e[1], e[0]) : 0.0;
  const Vec local = rotate(v_squeeze, -theta_e);
  const double speed = norm(local);
  if (speed == 0) return {0, 0};
  const Vec f = table_->at(table_eccentricity(eps), std::atan2(local[1], local[0]));
  const double k = film_constant(mu) * film_growth(eps);
  return rotate({-k * speed * f[0], -k * speed * f[1]}, theta_e);
}

Vec JournalBearing::force(const Vec& e, const Vec& v, double omega, double mu) const {
  // Booker: spinning at omega is squeezing at -(omega / 2) z x e.
  return squeeze_force(e, {v[0] + 0.5 * omega * e[1], v[1] - 0.5 * omega * e[0]}, mu);
}

Vec JournalBearing::velocity(const Vec& e, const Vec& load_force, double omega, double mu, double* beta_hint) const {
  const double eps = norm(e) / p_.clearance_m, theta_e = norm(e) > 0 ? std::atan2(e[1], e[0]) : 0.0;
  if (eps > contact_eccentricity_ratio())
    throw NumericalError(fmt::format("journal bearing: eccentricity ratio {:.4f} beyond {:.4f}: the outer rotor runs on the "
                                     "bore; neither the film nor asperity contact at roughness {:.3g} µm carries the load at "
                                     "this clearance, width and viscosity",
                                     eps, contact_eccentricity_ratio(), p_.surfaces.roughness_m * 1e6));
  // What the asperities carry does not move the journal: the film carries the rest.
  const Vec contact = contact_force(e);
  const Vec film_force{load_force[0] - contact[0], load_force[1] - contact[1]};
  const Vec whirl{-0.5 * omega * e[1], 0.5 * omega * e[0]};  // (omega / 2) z x e
  const double load = norm(film_force);
  if (load == 0) return whirl;
  const Vec local = rotate(film_force, -theta_e);
  const double target = std::atan2(local[1], local[0]);
  // The squeeze force opposes the squeeze velocity up to a rotation: find the direction beta
  // whose force -f(eps, beta) points along the load. The mismatch of directions rises through
  // its root as beta does.
  const AxisWeights weights = axis_weights(table_->eps, table_eccentricity(eps));  // stays while beta is searched
  auto off_target = [&](const Vec& f) { return wrap(std::atan2(-f[1], -f[0]) - target); };
  auto mismatch = [&](double beta) { return off_target(table_->at(weights, beta).first); };
  double beta = std::numeric_limits<double>::quiet_NaN();
  if (beta_hint && std::isfinite(*beta_hint)) {
    // From the earlier direction (the rotor moves little between calls): Newton's method on the
    // interpolant, whose slope in beta is exact, converges in three or four evaluations where
    // bracketing and regula falsi took eight to ten (a fifth of a micro-motion run). A step
    // that is large or goes the wrong way leaves it to the bracketing search below.
    double b = *beta_hint;
    for (int it = 0; it < 8; ++it) {
      const auto [f, df] = table_->at(weights, b);
      const double g = off_target(f);
      const double slope = (f[0] * df[1] - f[1] * df[0]) / (f[0] * f[0] + f[1] * f[1]);
      if (!(slope > 0) || !(std::abs(g) < 0.05 * slope)) break;
      b -= g / slope;
      if (std::abs(g) <= 1e-12 * slope || std::abs(g) <= 1e-13) {
        beta = b;
        break;
      }
    }
  }
  if (!std::isfinite(beta)) {
    const int columns = table_->betas;
    const double step = 2 * pi / columns;
    double lo = 0, hi = 0, g_lo = 0;
    bool found = false;
    if (beta_hint && std::isfinite(*beta_hint)) {  // a bracket around the earlier direction
      for (double width = 0.002; width < 0.5 && !found; width *= 4) {
        const double a = *beta_hint - width, b = *beta_hint + width;
        const double g_a = mismatch(a), g_b = mismatch(b);
        if (g_a <= 0 && g_b > 0 && g_b - g_a < pi) lo = a, hi = b, g_lo = g_a, found = true;
      }
    }
    double previous = found ? 0.0 : mismatch(0);  // the scan, only without a usable bracket
    for (int c = 1; c <= columns && !found; ++c) {
      const double g = mismatch(c * step);
      if (previous <= 0 && g > 0 && g - previous < pi) lo = (c - 1) * step, hi = c * step, g_lo = previous, found = true;
      previous = g;
    }
    if (!found) throw NumericalError(fmt::format("journal bearing: no squeeze direction carries a load at eps = {:.3f}", eps));
    // The mismatch is smooth in beta: regula falsi on the bracket.
    beta = illinois_root(mismatch, lo, g_lo, hi, mismatch(hi), 1e-12, 1e-13, 60);
  }
  if (beta_hint) *beta_hint = beta;
  const Vec f = table_->at(weights, beta).first;
  const double k = film_constant(mu) * film_growth(eps);
  const double speed = load / (k * norm(f));
  const Vec squeeze = rotate({speed * std::cos(beta), speed * std::sin(beta)}, theta_e);
  return {squeeze[0] + whirl[0], squeeze[1] + whirl[1]};
}

BearingState JournalBearing::state(const Vec& e, const Vec& v, double omega, double mu) const {
  BearingState s;
  const Vec f = force(e, v, omega, mu);
  s.eccentricity_ratio = norm(e) / p_.clearance_m;
  s.min_film_m = std::max(0.0, p_.clearance_m * (1 - s.eccentricity_ratio));
  s.film_parameter = p_.surfaces.roughness_m > 0 ? s.min_film_m / p_.surfaces.roughness_m : INFINITY;
  s.contact_load_N = norm(contact_force(e));
  s.contact_friction_torque_Nm = p_.surfaces.boundary_friction * s.contact_load_N * p_.radius_m;
  s.load_N = norm(f);
  // The load on the journal is -f; its angle to the line of centres.
  const double phi = norm(e) > 0 && s.load_N > 0 ? wrap(std::atan2(e[1], e[0]) - std::atan2(-f[1], -f[0])) : 0.0;
  s.attitude_deg = phi * 180 / pi;
  const double eps = std::min(s.eccentricity_ratio, 0.999);
  // Hamrock, Fundamentals of Fluid Film Lubrication (2004), ch. 10: Couette drag of the full
  // film plus the moment of the pressure resultant.
  s.film_friction_torque_Nm = 2 * pi * mu * std::abs(omega) * std::pow(p_.radius_m, 3) * p_.width_m /
                                  (p_.clearance_m * std::sqrt(1 - eps * eps)) +
                              0.5 * norm(e) * s.load_N * std::abs(std::sin(phi));
  s.friction_torque_Nm = s.film_friction_torque_Nm + s.contact_friction_torque_Nm;
  return s;
}

Vec JournalBearing::steady_position(const Vec& load_force, double omega, double mu, double* eps_hint) const {
  const double load = norm(load_force);
  if (load == 0) return {0, 0};
  // Film and asperity contact together (the contact along the line of centres).
  auto steady = [&](double eps) {
    const Vec e{eps * p_.clearance_m, 0}, film = force(e, {0, 0}, omega, mu), contact = contact_force(e);
    return Vec{film[0] + contact[0], film[1] + contact[1]};
  };
  // |F| grows monotonically with eps. Where the film alone carries the load (no asperity within
  // four roughnesses) the root lies below that eccentricity, and the contact's integral is never
  // needed; else up to the asperities pressed flat.
  auto excess = [&](double x) { return norm(steady(x)) - load; };
  const double sigma = p_.surfaces.roughness_m;
  const double film_only = sigma > 0 ? std::clamp(1 - 4 * sigma / p_.clearance_m, 0.0, 0.999) : max_eccentricity_ratio();
  double lo = 0, top = film_only, g_lo = -load, g_top = excess(film_only);
  if (g_top < 0) {
    const double hi = contact_eccentricity_ratio();
    lo = film_only, g_lo = g_top, top = hi, g_top = excess(hi);
    if (g_top < 0)
      throw NumericalError(fmt::format("journal bearing: the film and asperity contact (roughness {:.3g} µm) carry at most {:.1f} "
                                       "N at eps = {:.4f}, the load is {:.1f} N: the outer rotor would run on the bore",
                                       p_.surfaces.roughness_m * 1e6, g_top + load, hi, load));
  }
  // First within 5 % about a hint (a load close to an earlier one's).
  if (eps_hint && std::isfinite(*eps_hint) && *eps_hint > lo && *eps_hint < top) {
    const double a = std::max(lo, 0.95 * *eps_hint), b = std::min(top, 1.05 * *eps_hint);
    const double g_a = excess(a), g_b = excess(b);
    if (g_a <= 0 && g_b >= 0) lo = a, top = b, g_lo = g_a, g_top = g_b;
  }
  const double eps = illinois_root(excess, lo, g_lo, top, g_top, 1e-12, 1e-10 * load, 100);
  if (eps_hint) *eps_hint = eps;
  const Vec f = steady(eps);  // at theta_e = 0; rotate so that it points along the wanted force
  const double turn = std::atan2(load_force[1], load_force[0]) - std::atan2(f[1], f[0]);
  return rotate({eps * p_.clearance_m, 0}, turn);
}

std::pair<double, double> ocvirk_short_bearing(const BearingParameters& p, double eps, double omega, double mu) {
  const double load = mu * omega * p.radius_m * std::pow(p.width_m, 3) * eps *
                      std::sqrt(16 * eps * eps + pi * pi * (1 - eps * eps)) /
                      (4 * p.clearance_m * p.clearance_m * std::pow(1 - eps * eps, 2));
  const double attitude = std::atan(pi * std::sqrt(1 - eps * eps) / (4 * eps)) * 180 / pi;
  return {load, attitude};
}

}  // namespace gerosim::solver
