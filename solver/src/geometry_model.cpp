// The solver's view of a geometry table: checked columns, periodic C1 interpolation in angle.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "gerosim/core/error.hpp"
#include "gerosim/solver/pump_model.hpp"

namespace gerosim::solver {

namespace {
constexpr double deg = 3.14159265358979323846 / 180;

// Periodic cubic Hermite data for one DC and one feature: values and slopes per grid step.
struct Curve {
  std::vector<double> value, slope;  // slope in units per degree
  double eval(double u, double step, double* derivative = nullptr) const {
    const std::size_t n = value.size();
    double x = u / step;
    auto j = static_cast<std::size_t>(std::floor(x));
    const double s = x - static_cast<double>(j);
    j %= n;
    const std::size_t k = (j + 1) % n;
    const double s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    if (derivative)
      *derivative = ((6 * s2 - 6 * s) * value[j] + (3 * s2 - 4 * s + 1) * step * slope[j] + (-6 * s2 + 6 * s) * value[k] +
                     (3 * s2 - 2 * s) * step * slope[k]) /
                    step;
    return h00 * value[j] + h10 * step * slope[j] + h01 * value[k] + h11 * step * slope[k];
  }
};

// Fritsch-Carlson slopes: C1, and no overshoot, so areas and gaps never dip below zero.
std::vector<double> monotone_slopes(const std::vector<double>& f, double step) {
  const std::size_t n = f.size();
  std::vector<double> d(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double left = (f[j] - f[(j + n - 1) % n]) / step, right = (f[(j + 1) % n] - f[j]) / step;
    d[j] = left * right <= 0 ? 0.0 : 2 * left * right / (left + right);  // harmonic mean
  }
  return d;
}
}  // namespace

struct GeometryModel::Impl {
  int zo = 0, zi = 0;
  double period = 0, step = 0, width_m = 0, displacement = 0;
  // Per DC: volume (with the table's dV/dangle as slopes), then the other features.
  enum Feature { volume, area_s, area_d, dh_s, dh_d, gap_h, gap_l, wall, count };
  std::vector<std::array<Curve, count>> curves;
};

GeometryModel::GeometryModel(const table::Table& t) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  const auto& angles = t.angle.values;
  const std::size_t n = angles.size();
  if (n < 16) throw InputError(fmt::format("table has {} angles; the solver needs at least 16", n));
  m.period = t.angle.period;
  m.step = m.period / static_cast<double>(n);
  for (std::size_t j = 0; j < n; ++j)
    if (std::abs(angles[j] - angles[0] - j * m.step) > 1e-9 * m.period)
      throw InputError("table angle axis is not uniform over its period: the solver needs a uniform grid");
  if (std::abs(angles[0]) > 1e-12) throw InputError("table angle axis must start at 0 deg");
  if (!t.position_axes.empty())
    throw InputError("table has rotor-position axes; this solver reads fixed-position tables only");
  const auto info = nlohmann::json::parse(t.header_json);
  try {
    m.zi = info.at("pump").at("inner_teeth").get<int>();
    m.width_m = info.at("pump").at("width_mm").get<double>() * 1e-3;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("table header lacks pump data (inner_teeth, width_mm): {}", e.what()));
  }
  m.zo = t.chambers;
  if (m.zo != m.zi + 1) throw InputError(fmt::format("table has {} chambers for {} inner teeth", m.zo, m.zi));
  struct Source {
    const char* column;
    double scale;  // to SI
  };
  const Source sources[] = {{"volume", 1e-9},    {"area_suction", 1e-6}, {"area_delivery", 1e-6}, {"dh_suction", 1e-3},
                            {"dh_delivery", 1e-3}, {"gap_height", 1e-3},  {"gap_length", 1e-3}};
  const auto& dv = t.column("dvolume_dangle").data;
  const auto& u_inner = t.column("gap_inner_wall_speed").data;
  const auto& u_outer = t.column("gap_outer_wall_speed").data;
  const auto& u_seal = t.column("gap_seal_speed").data;
  m.curves.resize(m.zo);
  double swing = 0;
  for (int k = 0; k < m.zo; ++k) {
    for (int f = 0; f < Impl::wall; ++f) {
      const auto& data = t.column(sources[f].column).data;
      Curve& c = m.curves[k][f];
      for (std::size_t j = 0; j < n; ++j) c.value.push_back(data[t.index(0, j, k)] * sources[f].scale);
      if (f == Impl::volume) {
        for (std::size_t j = 0; j < n; ++j) c.slope.push_back(dv[t.index(0, j, k)] * 1e-9);
      } else {
        c.slope = monotone_slopes(c.value, m.step);
      }
    }
    Curve& w = m.curves[k][Impl::wall];
    // Couette: mean of the two walls' speeds, relative to the moving seal (docs/theory-solver.md).
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t i = t.index(0, j, k);
      w.value.push_back(1e-3 * (0.5 * (u_inner[i] + u_outer[i]) - u_seal[i]));
    }
    w.slope = monotone_slopes(w.value, m.step);
    const auto [lo, hi] = std::minmax_element(m.curves[k][Impl::volume].value.begin(), m.curves[k][Impl::volume].value.end());
    swing += *hi - *lo;
    if (!(*lo > 0)) throw InputError(fmt::format("table: chamber {} has a non-positive volume", k));
  }
  m.displacement = swing * m.zi / m.zo;
}

GeometryModel::~GeometryModel() = default;
GeometryModel::GeometryModel(GeometryModel&&) noexcept = default;
int GeometryModel::chambers() const { return impl_->zo; }
int GeometryModel::inner_teeth() const { return impl_->zi; }
double GeometryModel::period_deg() const { return impl_->period; }
double GeometryModel::width_m() const { return impl_->width_m; }
double GeometryModel::displacement_m3_per_rev() const { return impl_->displacement; }

GeometryModel::At GeometryModel::at(int k, double shaft_angle_deg) const {
  const Impl& m = *impl_;
  double u = std::fmod(shaft_angle_deg, m.period);
  if (u < 0) u += m.period;
  const auto& c = m.curves[k];
  At a;
  double dv_ddeg = 0;
  a.volume_m3 = c[Impl::volume].eval(u, m.step, &dv_ddeg);
  a.dvolume_dangle_m3_per_rad = dv_ddeg / deg;
  a.area_m2[0] = std::max(0.0, c[Impl::area_s].eval(u, m.step));
  a.area_m2[1] = std::max(0.0, c[Impl::area_d].eval(u, m.step));
  a.dh_m[0] = std::max(0.0, c[Impl::dh_s].eval(u, m.step));
  a.dh_m[1] = std::max(0.0, c[Impl::dh_d].eval(u, m.step));
  a.gap_height_m = std::max(0.0, c[Impl::gap_h].eval(u, m.step));
  a.gap_length_m = std::max(1e-6, c[Impl::gap_l].eval(u, m.step));
  a.wall_speed_m_per_rad = c[Impl::wall].eval(u, m.step);
  return a;
}

}  // namespace gerosim::solver
