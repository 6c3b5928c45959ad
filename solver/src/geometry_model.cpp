// The solver's view of a geometry table: checked columns, periodic C1 interpolation in angle,
// C1 cubic interpolation over the outer-rotor position grid of micro-motion tables.
#include <fmt/format.h>

#include <algorithm>
#include <utility>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <nlohmann/json.hpp>

#include "gerosim/core/error.hpp"
#include "gerosim/core/ranges.hpp"
#include "gerosim/solver/pump_model.hpp"
#include "interpolation.hpp"

namespace gerosim::solver {

namespace {
constexpr double deg = 3.14159265358979323846 / 180;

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

// Binomial low-pass of a periodic curve: each pass of (1/4, 1/2, 1/4) keeps the sum (so the cycle
// mean) and damps a wave of k steps by cos^2(pi / k).
void smooth_periodic(std::vector<double>& f, int passes) {
  const std::size_t n = f.size();
  std::vector<double> g(n);
  for (int pass = 0; pass < passes; ++pass) {
    for (std::size_t j = 0; j < n; ++j) g[j] = 0.25 * f[(j + n - 1) % n] + 0.5 * f[j] + 0.25 * f[(j + 1) % n];
    f.swap(g);
  }
}

}  // namespace

int gap_smoothing_passes(double step_deg) {
  // Each pass adds a variance of half a step squared.
  return static_cast<int>(std::lround(2 * gap_smoothing_deg * gap_smoothing_deg / (step_deg * step_deg)));
}

struct GeometryModel::Impl {
  int zo = 0, zi = 0;
  std::size_t angles = 0;
  double period = 0, step = 0, width_m = 0, displacement = 0;
  bool forces = false;
  double max_port_area_m2[2] = {0, 0};  // [suction, delivery], over chambers, angles, positions
  std::vector<double> dx, dy;  // position axes (m); empty: one position
  double tip_drag_m3 = 0;
  table::Table films;          // the lateral-film columns at the nominal position, if any
  // wall: the paper's Couette speed relative to the seal, wall_printed: the printed eq. (5)'s;
  // gap_k, lub_rel, lub_printed: the lubrication conductance 1/int h^-3 and Couette flows per
  // unit width (m2/rad) of the two forms; hm, dirx, diry: what a moving outer rotor needs.
  enum Feature { volume, area_s, area_d, dh_s, dh_d, gap_h, gap_l, wall, wall_printed, gap_k, lub_rel, lub_printed, hm, dirx,
                 diry, fox, foy, fix, fiy, ti, to, count };
  bool lubrication = false;  // the table has the lubrication gap columns (format 1.2)
  // Per [position][chamber][angle], a knot: the values of all features, then their slopes (per
  // degree). One interpolation reads two neighbouring knots (11 cache lines) and runs one loop
  // over the features, instead of gathering 4 numbers from each feature's own array.
  std::vector<double> knots;
  // wanted[coefficients][gap form][moving][feature]: 1 where at() interpolates the feature.
  std::array<std::array<std::array<std::array<double, count>, 2>, 4>, 3> wanted{};
  static constexpr std::size_t knot_size = 2 * count;
  const double* knot(std::size_t position, int k, std::size_t j) const {
    return knots.data() + ((position * static_cast<std::size_t>(zo) + static_cast<std::size_t>(k)) * angles + j) * knot_size;
  }
  double* knot(std::size_t position, int k, std::size_t j) { return const_cast<double*>(std::as_const(*this).knot(position, k, j)); }
  std::size_t positions() const { return dx.empty() ? 1 : dx.size() * dy.size(); }
  // A micro-motion table's volumes and their slopes again, per [chamber][angle][position]: the
  // bicubic over positions reads 16 of them at two angles, from 14 cache lines instead of 64.
  std::vector<std::array<double, 2>> volume_knots;
  const std::array<double, 2>* volume_knot(int k, std::size_t j) const {
    return volume_knots.data() + (static_cast<std::size_t>(k) * angles + j) * positions();
  }

  // The cubic Hermite basis at one shaft angle (value and d/d degree), for every chamber and feature.
  struct AngleBasis {
    std::size_t j = 0, jn = 0;
    double b[4] = {}, db[4] = {};
  };
  AngleBasis angle_basis(double shaft_angle_deg) const;
  // The weights of one outer-rotor position: bilinear over the cell's corners, and over the 4 x 4
  // nodes around it the bicubic (Catmull-Rom) of the volume and of its position derivatives.
  struct PositionWeights {
    int first_x = 0, first_y = 0;  // the 4 x 4 nodes' first
    int corners = 0, nodes = 0;    // with a nonzero weight, in the order they are summed
    struct Corner {
      int slot;  // 0 .. 3
      double w;
    } corner[4];
    struct Node {
      int slot;  // 4 a + c for node (first_x + a, first_y + c)
      double w, wdx, wdy;
    } node[16];
    // Grid positions of every corner and node slot, whatever its weight (off_grid: outside).
    static constexpr std::size_t off_grid = static_cast<std::size_t>(-1);
    std::size_t corner_position[4], node_position[16];
  };
  PositionWeights position_weights(double dx_m, double dy_m) const;
  // Every feature's Hermite interpolant in angle at one grid position.
  void features_at(int k, const AngleBasis& angle, std::size_t position, double* out) const {
    const double* a = knot(position, k, angle.j);
    const double* c = knot(position, k, angle.jn);
    for (int f = 0; f < count; ++f)
      out[f] = angle.b[0] * a[f] + angle.b[1] * a[count + f] + angle.b[2] * c[f] + angle.b[3] * c[count + f];
  }
  // The volume's interpolant and its slope in angle (per degree) at one grid position.
  std::array<double, 2> volume_at(int k, const AngleBasis& angle, std::size_t position) const {
    const double* b = angle.b;
    const double* db = angle.db;
    if (dx.empty()) {
      const double* a = knot(position, k, angle.j);
      const double* c = knot(position, k, angle.jn);
      const int v = volume, sv = count + volume;
      return {b[0] * a[v] + b[1] * a[sv] + b[2] * c[v] + b[3] * c[sv], db[0] * a[v] + db[1] * a[sv] + db[2] * c[v] + db[3] * c[sv]};
    }
    const std::array<double, 2>& ka = volume_knot(k, angle.j)[position];
    const std::array<double, 2>& kc = volume_knot(k, angle.jn)[position];
    return {b[0] * ka[0] + b[1] * ka[1] + b[2] * kc[0] + b[3] * kc[1], db[0] * ka[0] + db[1] * ka[1] + db[2] * kc[0] + db[3] * kc[1]};
  }
  // Chamber k from its features at the cell's corners ([corner][feature]) and its volumes at the
  // cell's nodes ([4 a + c]), or, without them, at the one position of a fixed table.
  At combine(const PositionWeights* position, const double* corner_features, const std::array<double, 2>* node_volumes,
             const double* mask, GapForm gaps) const;
  // Chamber k of a fixed-position table.
  At fixed_at(int k, const AngleBasis& angle, const double* mask, GapForm gaps) const {
    double features[count];
    features_at(k, angle, 0, features);
    const std::array<double, 2> volume[1] = {volume_at(k, angle, 0)};
    return combine(nullptr, features, volume, mask, gaps);
  }
};

namespace {

// The units gerosim-geom writes; the solver reads the columns in these and no others (a table
// that says "m3" must not be read as mm3).
void check_column_units(const table::Table& t) {
  static const std::map<std::string, std::string> expected{
      {"volume", "mm3"},           {"dvolume_dangle", "mm3_per_deg"},     {"area_suction", "mm2"},
      {"area_delivery", "mm2"},    {"dh_suction", "mm"},                  {"dh_delivery", "mm"},
      {"gap_height", "mm"},        {"gap_length", "mm"},                  {"gap_mean_height", "mm"},
      {"gap_inner_radius", "mm"},  {"gap_outer_radius", "mm"},            {"gap_inner_wall_speed", "mm_per_rad"},
      {"gap_outer_wall_speed", "mm_per_rad"}, {"gap_seal_speed", "mm_per_rad"}, {"force_inner_x", "mm2"},
      {"force_inner_y", "mm2"},    {"force_outer_x", "mm2"},              {"force_outer_y", "mm2"},
      {"torque_inner", "mm3"},     {"torque_outer", "mm3"},               {"contact_rotation", "deg"},
      {"contact_rotation_rate", "1"}};
  static const std::set<std::string> written{"mm", "mm2", "mm3", "mm4", "mm3_per_deg", "mm_per_rad", "deg", "1"};
  for (const table::Column& c : t.columns) {
    const auto it = expected.find(c.name);
    if (it != expected.end() ? c.unit != it->second : !written.count(c.unit))
      throw InputError(fmt::format("table column '{}' is in '{}': the solver reads it in {} (tables from gerosim-geom "
                                   "use these units; rebuild the table)",
                                   c.name, c.unit, it != expected.end() ? "'" + it->second + "'" : "mm, mm2, mm3, mm4, deg or 1"));
  }
}

struct PumpData {
  int inner_teeth = 0;
  double width_mm = 0;
};

// The header's pump: whole numbers where whole numbers are meant (7.9 teeth must not become 7)
// and a width a rotor can have.
PumpData pump_data(const std::string& header_json) {
  const auto info = nlohmann::json::parse(header_json, nullptr, false);
  const bool has = info.is_object() && info.contains("pump") && info["pump"].is_object();
  const nlohmann::json& teeth = has && info["pump"].contains("inner_teeth") ? info["pump"]["inner_teeth"] : nlohmann::json();
  const nlohmann::json& width = has && info["pump"].contains("width_mm") ? info["pump"]["width_mm"] : nlohmann::json();
  if (!teeth.is_number_integer() || !ranges::inner_teeth.contains(teeth.get<double>()))
    throw InputError(fmt::format("table header: pump.inner_teeth = {}: expected a whole number {}",
                                 teeth.is_null() ? "missing" : teeth.dump(), ranges::inner_teeth.text()));
  if (!width.is_number() || !ranges::rotor_width_mm.contains(width.get<double>()))
    throw InputError(fmt::format("table header: pump.width_mm = {}: expected a rotor width {} mm",
                                 width.is_null() ? "missing" : width.dump(), ranges::rotor_width_mm.text()));
  return {teeth.get<int>(), width.get<double>()};
}

}  // namespace

GeometryModel::GeometryModel(const table::Table& t) : GeometryModel(t, nullptr) {}

GeometryModel::GeometryModel(table::Table&& t) : GeometryModel(t, &t) {}

// `owned`: the same table, when the caller gives it up (its film columns are moved, not copied).
GeometryModel::GeometryModel(const table::Table& t, table::Table* owned) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  const auto& angles = t.angle.values;
  const std::size_t n = angles.size();
  if (n < 16) throw InputError(fmt::format("table has {} angles; the solver needs at least 16", n));
  m.angles = n;
  m.period = t.angle.period;
  m.step = m.period / static_cast<double>(n);
  for (std::size_t j = 0; j < n; ++j)
    if (std::abs(angles[j] - angles[0] - j * m.step) > 1e-9 * m.period)
      throw InputError("table angle axis is not uniform over its period: the solver needs a uniform grid");
  if (std::abs(angles[0]) > 1e-12) throw InputError("table angle axis must start at 0 deg");
  if (!t.position_axes.empty()) {
    if (t.position_axes.size() != 2 || t.position_axes[0].name != "outer_dx" || t.position_axes[1].name != "outer_dy" ||
        t.position_axes[0].unit != "mm" || t.position_axes[1].unit != "mm")
      throw InputError("table position axes must be outer_dx and outer_dy in mm (gerosim-geom build with [positions])");
    for (double v : t.position_axes[0].values) m.dx.push_back(v * 1e-3);
    for (double v : t.position_axes[1].values) m.dy.push_back(v * 1e-3);
    if (m.dx.size() < 2 || m.dy.size() < 2) throw InputError("table position axes need at least two values each");
  }
  check_column_units(t);
  const PumpData pump = pump_data(t.header_json);
  m.zi = pump.inner_teeth;
  m.width_m = pump.width_mm * 1e-3;
  m.zo = t.chambers;
  if (m.zo != m.zi + 1) throw InputError(fmt::format("table has {} chambers for {} inner teeth", m.zo, m.zi));
  // Lengths, areas and heights cannot be negative: a table that says so was not written by a
  // gerosim-geom, or was edited, and would give a leakage-free "result".
  for (const char* name : {"area_suction", "area_delivery", "dh_suction", "dh_delivery", "gap_height", "gap_length"}) {
    const auto& data = t.column(name).data;
    for (std::size_t i = 0; i < data.size(); ++i)
      if (!(data[i] >= 0))
        throw InputError(fmt::format("table column '{}' holds {} at angle {} deg, chamber {}: it must be >= 0", name,
                                     data[i], angles[(i / static_cast<std::size_t>(m.zo)) % n],
                                     i % static_cast<std::size_t>(m.zo)));
  }
  // A chamber's port opening is the overlap of the chamber and the kidney, so of the order of
  // the chamber's own area (synthetic tables for closed-form tests open wider): an area a
  // thousand times the largest chamber is a corrupt or hand-made table, not a pump.
  {
    const auto& volume_mm3 = t.column("volume").data;
    for (std::size_t i = 0; i < volume_mm3.size(); ++i)
      if (!(volume_mm3[i] > 0))
        throw InputError(fmt::format("table: chamber {} has a non-positive volume ({} mm3 at angle {} deg)",
                                     i % static_cast<std::size_t>(m.zo), volume_mm3[i],
                                     angles[(i / static_cast<std::size_t>(m.zo)) % n]));
    const double largest_mm2 = *std::max_element(volume_mm3.begin(), volume_mm3.end()) / (m.width_m * 1e3);
    for (const char* name : {"area_suction", "area_delivery"}) {
      const auto& data = t.column(name).data;
      for (std::size_t i = 0; i < data.size(); ++i)
        if (data[i] > 1e3 * largest_mm2)
          throw InputError(fmt::format("table column '{}' holds {:.6g} mm2 at angle {} deg, chamber {}: a thousand times "
                                       "more than the largest chamber's own area {:.6g} mm2",
                                       name, data[i], angles[(i / static_cast<std::size_t>(m.zo)) % n],
                                       i % static_cast<std::size_t>(m.zo), largest_mm2));
    }
  }
  for (int port = 0; port < 2; ++port) {
    const auto& data = t.column(port == 0 ? "area_suction" : "area_delivery").data;
    m.max_port_area_m2[port] = data.empty() ? 0.0 : *std::max_element(data.begin(), data.end()) * 1e-6;
  }
  m.forces = t.find_column("force_inner_x") != nullptr;
  struct Source {
    const char* column;
    double scale;  // to SI
  };
  const Source sources[] = {{"volume", 1e-9},      {"area_suction", 1e-6},  {"area_delivery", 1e-6}, {"dh_suction", 1e-3},
                            {"dh_delivery", 1e-3}, {"gap_height", 1e-3},    {"gap_length", 1e-3},    {"", 0},
                            {"", 0}, {"gap_film_conductance", 1e-6}, {"", 0}, {"", 0}, {"gap_mean_height", 1e-3},
                            {"gap_direction_x", 1}, {"gap_direction_y", 1},
                            {"force_outer_x", 1e-6}, {"force_outer_y", 1e-6}, {"force_inner_x", 1e-6}, {"force_inner_y", 1e-6},
                            {"torque_inner", 1e-9},  {"torque_outer", 1e-9}};
  const auto& dv = t.column("dvolume_dangle").data;
  const auto& u_inner = t.column("gap_inner_wall_speed").data;
  const auto& u_outer = t.column("gap_outer_wall_speed").data;
  const auto& u_seal = t.column("gap_seal_speed").data;
  // The printed eq. (5) needs the seal radii (every gerosim-geom table has them).
  static const std::vector<double> none;
  const auto& r_inner = t.find_column("gap_inner_radius") ? t.column("gap_inner_radius").data : none;
  const auto& r_outer = t.find_column("gap_outer_radius") ? t.column("gap_outer_radius").data : none;
  m.lubrication = t.find_column("gap_film_conductance") && t.find_column("gap_mean_height") &&
                  t.find_column("contact_rotation_rate") && t.find_column("gap_direction_x") && t.find_column("gap_direction_y");
  for (const char* name : {"gap_film_conductance", "gap_mean_height"})
    if (const table::Column* c = t.find_column(name))
      for (std::size_t i = 0; i < c->data.size(); ++i)
        if (!(c->data[i] >= 0))
          throw InputError(fmt::format("table column '{}' holds {} at angle {} deg, chamber {}: it must be >= 0", name,
                                       c->data[i], angles[(i / static_cast<std::size_t>(m.zo)) % n], i % static_cast<std::size_t>(m.zo)));
  const std::vector<double>* rate = m.lubrication ? &t.column("contact_rotation_rate").data : nullptr;
  const std::vector<double>* hm = m.lubrication ? &t.column("gap_mean_height").data : nullptr;
  const std::vector<double>* ht = &t.column("gap_height").data;
  const double gear = static_cast<double>(m.zi) / m.zo;
  const std::size_t positions = m.positions();
  m.knots.assign(positions * static_cast<std::size_t>(m.zo) * n * Impl::knot_size, 0.0);
  for (auto coefficients : {Coefficients::none, Coefficients::outer_force, Coefficients::all})
    for (auto gaps : {GapForm::paper_relative, GapForm::paper_printed, GapForm::lubrication_relative, GapForm::lubrication_printed})
      for (bool moving : {false, true}) {
        auto& w = m.wanted[static_cast<std::size_t>(coefficients)][static_cast<std::size_t>(gaps)][moving ? 1 : 0];
        for (int f : {Impl::volume, Impl::area_s, Impl::area_d, Impl::dh_s, Impl::dh_d, Impl::gap_h}) w[f] = 1;
        switch (gaps) {
          case GapForm::paper_relative: w[Impl::gap_l] = w[Impl::wall] = 1; break;
          case GapForm::paper_printed: w[Impl::gap_l] = w[Impl::wall_printed] = 1; break;
          case GapForm::lubrication_relative: w[Impl::gap_k] = w[Impl::lub_rel] = 1; break;
          case GapForm::lubrication_printed: w[Impl::gap_k] = w[Impl::lub_printed] = 1; break;
        }
        if (uses_lubrication_columns(gaps) && moving) w[Impl::hm] = w[Impl::dirx] = w[Impl::diry] = 1;
        if (m.forces && coefficients != Coefficients::none) {
          w[Impl::fox] = w[Impl::foy] = 1;
          if (coefficients == Coefficients::all)
            for (int f : {Impl::fix, Impl::fiy, Impl::ti, Impl::to}) w[f] = 1;
        }
      }
  std::vector<double> curve(n), slope(n);
  for (std::size_t p = 0; p < positions; ++p)
    for (int k = 0; k < m.zo; ++k)
      for (int f = 0; f < Impl::count; ++f) {
        if (f >= Impl::fox && !m.forces) continue;
        const bool lubrication_feature = f >= Impl::gap_k && f <= Impl::diry;
        if (lubrication_feature && !m.lubrication) continue;
        const bool computed = f == Impl::wall || f == Impl::wall_printed || f == Impl::lub_rel || f == Impl::lub_printed;
        const std::vector<double>* data = computed ? nullptr : &t.column(sources[f].column).data;
        for (std::size_t j = 0; j < n; ++j) {
          const std::size_t i = t.index(p, j, k);
          // Couette (docs/theory-solver.md): relative to the moving seal, the mean of the two walls'
          // speeds (times h_t, the paper; the lubrication form carries h_m and the drive rotor's
          // contact-rotation rate), or the paper's printed eq. (5), (h/2)(omega_o r_o - omega_i r_i).
          const double drive = rate ? 1 + (*rate)[i] : 1.0;
          switch (f) {
            case Impl::wall: curve[j] = 1e-3 * (0.5 * (u_inner[i] + u_outer[i]) - u_seal[i]); break;
            case Impl::wall_printed: curve[j] = r_inner.empty() ? 0.0 : 1e-3 * 0.5 * (gear * r_outer[i] - r_inner[i]); break;
            case Impl::lub_rel:
              curve[j] = 1e-6 * ((*hm)[i] * 0.5 * (u_inner[i] * drive + u_outer[i]) - (*ht)[i] * u_seal[i]);
              break;
            case Impl::lub_printed:
              curve[j] = r_inner.empty() ? 0.0 : 1e-6 * (*hm)[i] * 0.5 * (gear * r_outer[i] - drive * r_inner[i]);
              break;
            default: curve[j] = (*data)[i] * sources[f].scale;
          }
        }
        // The lubrication integrals of a polyline profile wiggle by a few per cent as the seal
        // passes its vertices (about 3 deg apart on G78's STL), and the integrator resolved the
        // wiggles (17 % of its steps on G78): smoothed over gap_smoothing_deg they keep their
        // cycle mean. The paper's h_t and l_t stay as read, so that form still reproduces it.
        if (f >= Impl::gap_k && f <= Impl::hm) smooth_periodic(curve, gap_smoothing_passes(m.step));
        if (f == Impl::volume) {
          for (std::size_t j = 0; j < n; ++j) slope[j] = dv[t.index(p, j, k)] * 1e-9;
        } else if (f >= Impl::fox || computed || f == Impl::dirx || f == Impl::diry) {  // signed and smooth: plain central differences
          for (std::size_t j = 0; j < n; ++j) slope[j] = (curve[(j + 1) % n] - curve[(j + n - 1) % n]) / (2 * m.step);
        } else {
          slope = monotone_slopes(curve, m.step);
        }
        for (std::size_t j = 0; j < n; ++j) {
          double* knot = m.knot(p, k, j);
          knot[f] = curve[j], knot[Impl::count + f] = slope[j];
        }
        if (f == Impl::volume && !(*std::min_element(curve.begin(), curve.end()) > 0))
          throw InputError(fmt::format("table: chamber {} has a non-positive volume", k));
      }
  if (!m.dx.empty()) {
    m.volume_knots.resize(static_cast<std::size_t>(m.zo) * n * positions);
    for (int k = 0; k < m.zo; ++k)
      for (std::size_t j = 0; j < n; ++j)
        for (std::size_t p = 0; p < positions; ++p) {
          const double* knot = m.knot(p, k, j);
          m.volume_knots[(static_cast<std::size_t>(k) * n + j) * positions + p] = {knot[Impl::volume], knot[Impl::count + Impl::volume]};
        }
  }
  // Displacement at the grid point nearest the nominal position (the table's own for a fixed one).
  // (A fixed-position table is its own nominal position: no copy of its megabytes.)
  std::optional<table::Table> nominal_copy;
  const table::Table& nominal = t.position_axes.empty() ? t : nominal_copy.emplace(table::nominal_position(t));
  if (const table::Column* shear = nominal.find_column("gap_shear_integral"); shear && m.lubrication) {
    const auto& rate_n = nominal.column("contact_rotation_rate").data;
    const auto& ui = nominal.column("gap_inner_wall_speed").data;
    const auto& uo = nominal.column("gap_outer_wall_speed").data;
    for (std::size_t i = 0; i < shear->data.size(); ++i) {
      const double slide = 1e-3 * (ui[i] * (1 + rate_n[i]) - uo[i]);  // m per rad of shaft angle
      m.tip_drag_m3 += m.width_m * shear->data[i] * slide * slide / static_cast<double>(n);
    }
  }
  if (FaceFilms::available(nominal)) {
    m.films.header_json = nominal.header_json;
    m.films.angle = nominal.angle;
    m.films.chambers = nominal.chambers;
    // Our own nominal copy, or a table the caller gave up, is moved from; the caller's is copied.
    table::Table* movable = nominal_copy ? &*nominal_copy : owned;
    if (movable) {
      for (table::Column& c : movable->columns)
        if (c.name.rfind("film_", 0) == 0) m.films.columns.push_back(std::move(c));
    } else {
      for (const table::Column& c : nominal.columns)
        if (c.name.rfind("film_", 0) == 0) m.films.columns.push_back(c);
    }
  }
  double swing = 0;
  for (int k = 0; k < m.zo; ++k) {
    double lo = 1e300, hi = -1e300;
    for (std::size_t j = 0; j < n; ++j) {
      const double v = nominal.column("volume").data[nominal.index(0, j, k)];
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
    swing += (hi - lo) * 1e-9;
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
double GeometryModel::displacement_m3_per_rev(double dx_m, double dy_m) const {
  if (!has_positions() || (dx_m == 0 && dy_m == 0)) return impl_->displacement;
  // The swing of every chamber over the table's angles at that position (bicubic in position).
  const std::size_t n = static_cast<std::size_t>(std::lround(impl_->period / impl_->step));
  double swing = 0;
  for (int k = 0; k < impl_->zo; ++k) {
    double lo = 1e300, hi = -1e300;
    for (std::size_t j = 0; j < n; ++j) {
      const double v = at(k, impl_->step * static_cast<double>(j), dx_m, dy_m).volume_m3;
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
    swing += hi - lo;
  }
  return swing * impl_->zi / impl_->zo;
}
bool GeometryModel::has_forces() const { return impl_->forces; }
bool GeometryModel::has_lubrication_gaps() const { return impl_->lubrication; }
double GeometryModel::tip_drag_m3() const { return impl_->tip_drag_m3; }
bool GeometryModel::has_face_films() const { return FaceFilms::available(impl_->films); }
FaceFilms GeometryModel::face_films(double port_side_m, double cover_side_m, double viscosity_Pa_s) const {
  return FaceFilms(impl_->films, port_side_m, cover_side_m, viscosity_Pa_s);
}
double GeometryModel::max_port_area_m2(int port) const { return impl_->max_port_area_m2[port]; }

void require_working_ports(const GeometryModel& geometry, const std::string& table_path) {
  for (int port = 0; port < 2; ++port)
    if (!(geometry.max_port_area_m2(port) > 0))
      throw InputError(fmt::format("{}: the {} port never opens to any chamber (its area is 0 at every angle): a pump "
                                   "without it cannot run; check the port outline's position against the rotors "
                                   "(gerosim-geom audit)",
                                   table_path, port == 0 ? "suction" : "delivery"));
}
bool GeometryModel::has_positions() const { return !impl_->dx.empty(); }
std::array<double, 4> GeometryModel::position_range_m() const {
  const Impl& m = *impl_;
  if (m.dx.empty()) return {0, 0, 0, 0};
  return {m.dx.front(), m.dx.back(), m.dy.front(), m.dy.back()};
}

GeometryModel::Impl::AngleBasis GeometryModel::Impl::angle_basis(double shaft_angle_deg) const {
  double u = std::fmod(shaft_angle_deg, period);
  if (u < 0) u += period;
  const double x = u / step;
  AngleBasis a;
  a.j = static_cast<std::size_t>(std::floor(x));
  const double s = x - static_cast<double>(a.j);
  a.j %= angles;
  a.jn = (a.j + 1) % angles;
  const double s2 = s * s, s3 = s2 * s, h = step;
  const double b[4] = {2 * s3 - 3 * s2 + 1, (s3 - 2 * s2 + s) * h, -2 * s3 + 3 * s2, (s3 - s2) * h};
  const double db[4] = {(6 * s2 - 6 * s) / h, 3 * s2 - 4 * s + 1, (-6 * s2 + 6 * s) / h, 3 * s2 - 2 * s};
  std::copy(std::begin(b), std::end(b), a.b);
  std::copy(std::begin(db), std::end(db), a.db);
  return a;
}

GeometryModel::Impl::PositionWeights GeometryModel::Impl::position_weights(double dx_m, double dy_m) const {
  PositionWeights p;
  const int nx = static_cast<int>(dx.size()), ny = static_cast<int>(dy.size());
  const AxisWeights wx = axis_weights(dx, dx_m), wy = axis_weights(dy, dy_m);
  p.first_x = wx.first, p.first_y = wy.first;
  const int ix = wx.first + 1, iy = wy.first + 1;
  const double sx = std::clamp((dx_m - dx[ix]) / (dx[ix + 1] - dx[ix]), 0.0, 1.0);
  const double sy = std::clamp((dy_m - dy[iy]) / (dy[iy + 1] - dy[iy]), 0.0, 1.0);
  const std::size_t positions[4] = {static_cast<std::size_t>(ix * ny + iy), static_cast<std::size_t>((ix + 1) * ny + iy),
                                    static_cast<std::size_t>(ix * ny + iy + 1), static_cast<std::size_t>((ix + 1) * ny + iy + 1)};
  const double weights[4] = {(1 - sx) * (1 - sy), sx * (1 - sy), (1 - sx) * sy, sx * sy};
  for (int i = 0; i < 4; ++i) {
    p.corner_position[i] = positions[i];
    if (weights[i] != 0) p.corner[p.corners++] = {i, weights[i]};
  }
  for (int a = 0; a < 4; ++a)
    for (int c = 0; c < 4; ++c) {
      const int jx = wx.first + a, jy = wy.first + c;
      const bool on_grid = jx >= 0 && jx < nx && jy >= 0 && jy < ny;
      p.node_position[4 * a + c] = on_grid ? static_cast<std::size_t>(jx * ny + jy) : PositionWeights::off_grid;
      if (!on_grid) continue;
      const double w = wx.w[a] * wy.w[c], wdx = wx.dw[a] * wy.w[c], wdy = wx.w[a] * wy.dw[c];
      if (w == 0 && wdx == 0 && wdy == 0) continue;
      p.node[p.nodes++] = {4 * a + c, w, wdx, wdy};
    }
  return p;
}

GeometryModel::At GeometryModel::Impl::combine(const PositionWeights* position, const double* corner_features,
                                               const std::array<double, 2>* node_volumes, const double* mask,
                                               GapForm gaps) const {
  double value[count], dvalue_dangle = 0, dvolume_dpos[2] = {0, 0};
  std::fill(std::begin(value), std::end(value), 0.0);
  if (!position) {
    for (int f = 0; f < count; ++f) value[f] += 1.0 * mask[f] * corner_features[f];
    dvalue_dangle = node_volumes[0][1];
  } else {
    // The rest: bilinear in the cell.
    for (int i = 0; i < position->corners; ++i) {
      const double w = position->corner[i].w;
      const double* features = corner_features + position->corner[i].slot * count;
      for (int f = 0; f < count; ++f) value[f] += w * mask[f] * features[f];
    }
    // Volume: bicubic over the 4 x 4 nodes around the cell.
    value[volume] = 0;
    for (int i = 0; i < position->nodes; ++i) {
      const PositionWeights::Node& node = position->node[i];
      const auto [v, slope] = node_volumes[node.slot];
      value[volume] += node.w * v;
      dvalue_dangle += node.w * slope;
      dvolume_dpos[0] += node.wdx * v, dvolume_dpos[1] += node.wdy * v;
    }
  }
  At r{};
  r.volume_m3 = value[volume];
  r.dvolume_dangle_m3_per_rad = dvalue_dangle / deg;
  r.area_m2[0] = std::max(0.0, value[area_s]);
  r.area_m2[1] = std::max(0.0, value[area_d]);
  r.dh_m[0] = std::max(0.0, value[dh_s]);
  r.dh_m[1] = std::max(0.0, value[dh_d]);
  r.gap_height_m = std::max(0.0, value[gap_h]);
  r.gap_length_m = std::max(1e-6, value[gap_l]);
  r.wall_speed_m_per_rad = gaps == GapForm::paper_printed ? value[wall_printed] : value[wall];
  r.gap_conductance_m2 = std::max(0.0, value[gap_k]);
  r.couette_m2_per_rad = gaps == GapForm::lubrication_printed ? value[lub_printed] : value[lub_rel];
  r.gap_mean_height_m = std::max(0.0, value[hm]);
  r.gap_direction[0] = value[dirx], r.gap_direction[1] = value[diry];
  r.force_inner_m2[0] = value[fix], r.force_inner_m2[1] = value[fiy];
  r.force_outer_m2[0] = value[fox], r.force_outer_m2[1] = value[foy];
  r.torque_inner_m3 = value[ti], r.torque_outer_m3 = value[to];
  r.dvolume_dposition_m2[0] = dvolume_dpos[0], r.dvolume_dposition_m2[1] = dvolume_dpos[1];
  return r;
}

namespace {
void require_lubrication_columns(bool has, GapForm gaps) {
  if (uses_lubrication_columns(gaps) && !has)
    throw InputError("the table has no lubrication gap columns (format 1.1): rebuild it with this gerosim-geom, or set "
                     "[gaps] model = \"paper\" in the operating file");
}
}  // namespace

GeometryModel::At GeometryModel::at(int k, double shaft_angle_deg, double dx_m, double dy_m, Coefficients coefficients,
                                    GapForm gaps, bool moving) const {
  const Impl& m = *impl_;
  require_lubrication_columns(m.lubrication, gaps);
  // 1 for the features this gap form and these coefficients need, 0 for the others (they read
  // as 0): interpolating all of them in one loop costs less than choosing.
  const double* mask = m.wanted[static_cast<std::size_t>(coefficients)][static_cast<std::size_t>(gaps)][moving ? 1 : 0].data();
  const Impl::AngleBasis angle = m.angle_basis(shaft_angle_deg);
  if (m.dx.empty()) return m.fixed_at(k, angle, mask, gaps);
  const Impl::PositionWeights position = m.position_weights(dx_m, dy_m);
  double features[4 * Impl::count];
  std::array<double, 2> volumes[16];
  for (int i = 0; i < position.corners; ++i) {
    const int slot = position.corner[i].slot;
    m.features_at(k, angle, position.corner_position[slot], features + slot * Impl::count);
  }
  for (int i = 0; i < position.nodes; ++i) {
    const int slot = position.node[i].slot;
    volumes[slot] = m.volume_at(k, angle, position.node_position[slot]);
  }
  return m.combine(&position, features, volumes, mask, gaps);
}

void GeometryModel::at_every_chamber(double shaft_angle_deg, double dx_m, double dy_m, Coefficients coefficients, GapForm gaps,
                                     bool moving, At* out, Workspace& workspace) const {
  const Impl& m = *impl_;
  require_lubrication_columns(m.lubrication, gaps);
  const double* mask = m.wanted[static_cast<std::size_t>(coefficients)][static_cast<std::size_t>(gaps)][moving ? 1 : 0].data();
  const Impl::AngleBasis angle = m.angle_basis(shaft_angle_deg);
  const std::size_t zo = static_cast<std::size_t>(m.zo);
  if (m.dx.empty()) {
    for (int k = 0; k < m.zo; ++k) out[k] = m.fixed_at(k, angle, mask, gaps);
    return;
  }
  const Impl::PositionWeights position = m.position_weights(dx_m, dy_m);
  // Every corner and every node on the grid of the cell, whatever their weights now: the next
  // call at this angle may weigh them otherwise.
  if (workspace.table != &m || workspace.angle_deg != shaft_angle_deg || workspace.first_x != position.first_x ||
      workspace.first_y != position.first_y) {
    workspace.corner_features.resize(zo * 4 * Impl::count);
    workspace.node_volumes.assign(zo * 16, {0.0, 0.0});
    for (int k = 0; k < m.zo; ++k) {
      const std::size_t chamber = static_cast<std::size_t>(k);
      for (int i = 0; i < 4; ++i)
        m.features_at(k, angle, position.corner_position[i], &workspace.corner_features[(chamber * 4 + i) * Impl::count]);
      for (int slot = 0; slot < 16; ++slot)
        if (const std::size_t p = position.node_position[slot]; p != Impl::PositionWeights::off_grid)
          workspace.node_volumes[chamber * 16 + slot] = m.volume_at(k, angle, p);
    }
    workspace.table = &m, workspace.angle_deg = shaft_angle_deg;
    workspace.first_x = position.first_x, workspace.first_y = position.first_y;
  }
  for (int k = 0; k < m.zo; ++k)
    out[k] = m.combine(&position, &workspace.corner_features[static_cast<std::size_t>(k) * 4 * Impl::count],
                       &workspace.node_volumes[static_cast<std::size_t>(k) * 16], mask, gaps);
}

}  // namespace gerosim::solver
