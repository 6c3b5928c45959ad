#include "gerosim/solver/pump_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <limits>

#include "gerosim/core/error.hpp"
#include "gerosim/solver/ode.hpp"

namespace gerosim::solver {

namespace {
constexpr double pi = 3.14159265358979323846;
constexpr double to_lpm = 60000.0;  // m^3/s -> L/min

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError(what);
}

// The pump as an ODE system. State: chamber pressures, suction and delivery port pressures
// (Pa, absolute), then four running integrals for the cycle means: mass from the suction
// boundary, mass to the delivery boundary, mass through the lateral gap (kg), and the time
// integral of the delivery port pressure (Pa s).
class PumpOde : public OdeSystem {
public:
  PumpOde(const GeometryModel& g, const ModelParameters& m, const OperatingPoint& op)
      : geometry_(g), model_(m), point_(op), fluid_(m.fluid), zo_(g.chambers()) {
    omega_ = 2 * pi * op.speed_rpm / 60;
    degrees_per_s_ = 6 * op.speed_rpm;
    lateral_conductance_ = m.lateral_leakage
                               ? std::pow(m.lateral_gap_height_m, 3) * m.lateral_gap_width_m / (12 * m.lateral_gap_length_m)
                               : 0.0;
    if (op.load_orifice_area_m2) load_dh_ = std::sqrt(4 * *op.load_orifice_area_m2 / pi);
    if (op.inlet_orifice_area_m2) inlet_dh_ = std::sqrt(4 * *op.inlet_orifice_area_m2 / pi);
  }

  std::size_t size() const override { return zo_ + 2 + 4; }
  std::size_t suction_index() const { return zo_; }
  std::size_t delivery_index() const { return zo_ + 1; }
  std::size_t integral_index(int i) const { return zo_ + 2 + i; }
  double angle_at(double t) const { return degrees_per_s_ * t; }
  const Fluid& fluid() const { return fluid_; }

  // Orifice, paper eq. (4), with Cd = cd_max tanh(2 lambda / lambda_crit): the flow number
  // lambda = D_H / nu sqrt(2 |dp| / rho) makes the flow laminar (linear in dp) near dp = 0, so
  // there is no 1/sqrt(0) in the Jacobian. Mass flow from a to b.
  double orifice(double pa, double pb, double area, double dh, double cd_max) const {
    if (area <= 0 || dh <= 0) return 0;
    const double dp = pa - pb, rho = fluid_.density(0.5 * (pa + pb));
    const double speed = std::sqrt(2 * std::abs(dp) / rho);
    const double lambda = dh * rho / fluid_.viscosity() * speed;
    const double cd = cd_max * std::tanh(2 * lambda / model_.critical_flow_number);
    return (dp >= 0 ? 1.0 : -1.0) * rho * cd * area * speed;
  }

  struct Flows {
    double from_suction_boundary, to_delivery_boundary, lateral;
  };

  // Computes ydot; returns the boundary flows for the outputs.
  Flows evaluate(double t, const double* y, double* ydot) const {
    const double angle = angle_at(t);
    const double ps = y[suction_index()], pd = y[delivery_index()];
    double into_suction_port = 0, into_delivery_port = 0;
    std::vector<GeometryModel::At> at(zo_);
    for (int k = 0; k < zo_; ++k) at[k] = geometry_.at(k, angle);
    std::vector<double> net(zo_, 0.0);
    for (int k = 0; k < zo_; ++k) {
      const double pk = y[k];
      const double from_s = orifice(ps, pk, at[k].area_m2[0], at[k].dh_m[0], model_.cd_max);
      const double from_d = orifice(pd, pk, at[k].area_m2[1], at[k].dh_m[1], model_.cd_max);
      net[k] += from_s + from_d;
      into_suction_port -= from_s;
      into_delivery_port -= from_d;
      if (model_.radial_leakage) {
        // Paper eq. (5) towards DC k+1: Poiseuille through the tip gap plus Couette drag at the
        // mean of the two walls' speeds (docs/theory-solver.md derives it).
        const int next = (k + 1) % zo_;
        const double h = at[k].gap_height_m;
        const double rho = fluid_.density(0.5 * (pk + y[next]));
        const double q = geometry_.width_m() *
                         (h * h * h / (12 * fluid_.viscosity() * at[k].gap_length_m) * (pk - y[next]) +
                          h * at[k].wall_speed_m_per_rad * omega_);
        net[k] -= rho * q;
        net[next] += rho * q;
      }
    }
    const double lateral = lateral_conductance_ * fluid_.density(0.5 * (ps + pd)) / fluid_.viscosity() * (pd - ps);
    into_delivery_port -= lateral;
    into_suction_port += lateral;
    Flows flows{};
    flows.lateral = lateral;
    // Boundaries.
    if (point_.inlet_orifice_area_m2) {
      const double inflow = orifice(point_.suction_pressure_Pa, ps, *point_.inlet_orifice_area_m2, inlet_dh_, model_.cd_max);
      flows.from_suction_boundary = inflow;
      into_suction_port += inflow;
    } else {
      flows.from_suction_boundary = -into_suction_port;  // the boundary supplies what the port gives
      into_suction_port = 0;
    }
    if (point_.load_orifice_area_m2) {
      const double out = orifice(pd, point_.suction_pressure_Pa, *point_.load_orifice_area_m2, load_dh_,
                                 model_.load_discharge_coefficient);
      flows.to_delivery_boundary = out;
      into_delivery_port -= out;
    } else {
      flows.to_delivery_boundary = into_delivery_port;
      into_delivery_port = 0;
    }
    if (ydot) {
      for (int k = 0; k < zo_; ++k) {
        double rho, drho;
        fluid_.density_and_derivative(y[k], rho, drho);
        // Paper eq. (3): dp/dt = (sum of mass flows in - rho dV/dt) / (V drho/dp).
        ydot[k] = (net[k] - rho * at[k].dvolume_dangle_m3_per_rad * omega_) / (at[k].volume_m3 * drho);
      }
      auto port_rate = [&](double p, double volume, double inflow) {
        double rho, drho;
        fluid_.density_and_derivative(p, rho, drho);
        return inflow / (volume * drho);
      };
      ydot[suction_index()] = point_.inlet_orifice_area_m2 ? port_rate(ps, model_.suction_port_volume_m3, into_suction_port) : 0;
      ydot[delivery_index()] = point_.load_orifice_area_m2 ? port_rate(pd, model_.delivery_port_volume_m3, into_delivery_port) : 0;
      ydot[integral_index(0)] = flows.from_suction_boundary;
      ydot[integral_index(1)] = flows.to_delivery_boundary;
      ydot[integral_index(2)] = flows.lateral;
      ydot[integral_index(3)] = pd;
    }
    return flows;
  }

  int rhs(double t, const double* y, double* ydot) override {
    for (std::size_t i = 0; i < zo_ + 2u; ++i)
      if (!(y[i] > 0) || !std::isfinite(y[i])) return 1;  // recoverable: CVODE retries smaller
    evaluate(t, y, ydot);
    for (std::size_t i = 0; i < size(); ++i)
      if (!std::isfinite(ydot[i])) return 1;
    return 0;
  }

  std::string describe(double t, const std::vector<double>& y) const override {
    std::string pressures;
    for (int k = 0; k < zo_; ++k) pressures += fmt::format("{}{:.4g}", k ? ", " : "", y[k] / 1e5);
    return fmt::format("t = {:.6g} s (shaft angle {:.3f} deg, {:.0f} rpm), chamber pressures [{}] bar abs, "
                       "suction port {:.4g}, delivery port {:.4g} bar abs",
                       t, angle_at(t), point_.speed_rpm, pressures, y[suction_index()] / 1e5, y[delivery_index()] / 1e5);
  }
  std::string component_name(std::size_t i) const override {
    if (i < static_cast<std::size_t>(zo_)) return fmt::format("p_DC{}", i);
    if (i == suction_index()) return "p_suction_port";
    if (i == delivery_index()) return "p_delivery_port";
    return fmt::format("integral{}", i - zo_ - 2);
  }

private:
  const GeometryModel& geometry_;
  const ModelParameters& model_;
  const OperatingPoint& point_;
  Fluid fluid_;
  int zo_;
  double omega_ = 0, degrees_per_s_ = 0, lateral_conductance_ = 0, load_dh_ = 0, inlet_dh_ = 0;
};
}  // namespace

void ModelParameters::check() const {
  fluid.check();
  require(cd_max > 0 && cd_max <= 1, fmt::format("cd_max = {} must be in (0, 1]", cd_max));
  require(critical_flow_number > 0, fmt::format("critical_flow_number = {} must be > 0", critical_flow_number));
  require(suction_port_volume_m3 > 0, "suction port volume must be > 0");
  require(delivery_port_volume_m3 > 0, "delivery volume must be > 0");
  require(load_discharge_coefficient > 0 && load_discharge_coefficient <= 1, "load discharge coefficient must be in (0, 1]");
  require(lateral_gap_height_m >= 0 && lateral_gap_width_m >= 0 && lateral_gap_length_m > 0,
          "lateral gap: height and width must be >= 0, length > 0");
}

void OperatingPoint::check() const {
  require(std::isfinite(speed_rpm) && speed_rpm > 0, fmt::format("speed {} rpm must be > 0", speed_rpm));
  require(speed_rpm <= 30000, fmt::format("speed {} rpm is beyond 30000 rpm", speed_rpm));
  require(suction_pressure_Pa > 0, fmt::format("suction pressure {} Pa abs must be > 0", suction_pressure_Pa));
  require(delivery_pressure_Pa.has_value() != load_orifice_area_m2.has_value(),
          "give exactly one delivery condition: a delivery pressure or a load orifice area");
  if (delivery_pressure_Pa)
    require(*delivery_pressure_Pa > 0, fmt::format("delivery pressure {} Pa abs must be > 0", *delivery_pressure_Pa));
  if (load_orifice_area_m2)
    require(*load_orifice_area_m2 > 0, fmt::format("load orifice area {} m2 must be > 0", *load_orifice_area_m2));
  if (inlet_orifice_area_m2) require(*inlet_orifice_area_m2 > 0, "inlet orifice area must be > 0");
}

Result solve(const GeometryModel& geometry, const ModelParameters& model, const OperatingPoint& point,
             const SolveOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  model.check();
  point.check();
  PumpOde ode(geometry, model, point);
  const int zo = geometry.chambers();
  const double cycle_s = geometry.period_deg() / (6 * point.speed_rpm);
  const double q_theoretical = geometry.displacement_m3_per_rev() * point.speed_rpm / 60;
  const Fluid& fluid = ode.fluid();

  std::vector<double> y(ode.size(), 0.0);
  for (int k = 0; k < zo; ++k) y[k] = point.suction_pressure_Pa;
  y[ode.suction_index()] = point.suction_pressure_Pa;
  if (point.delivery_pressure_Pa) {
    y[ode.delivery_index()] = *point.delivery_pressure_Pa;
  } else {  // start from the pressure the theoretical flow would need through the load orifice
    const double rho = fluid.density(point.suction_pressure_Pa);
    const double v = q_theoretical / (model.load_discharge_coefficient * *point.load_orifice_area_m2);
    y[ode.delivery_index()] = point.suction_pressure_Pa + 0.5 * rho * v * v;
  }
  IntegratorOptions io;
  io.relative_tolerance = options.relative_tolerance;
  io.absolute_tolerance.assign(ode.size(), 1.0);  // 1 Pa on pressures
  const double mass_per_cycle = std::max(q_theoretical * cycle_s * fluid.density(1e5), 1e-12);
  for (int i = 0; i < 3; ++i) io.absolute_tolerance[ode.integral_index(i)] = 1e-8 * mass_per_cycle;
  io.absolute_tolerance[ode.integral_index(3)] = 1e-6 * cycle_s * 1e5;
  io.max_step = cycle_s / (4.0 * zo);  // never step over a port event
  CvodeIntegrator integrator(ode, 0.0, y, io);

  Result r;
  r.point = point;
  r.theoretical_flow_lpm = q_theoretical * to_lpm;
  std::vector<double> flow_history, pressure_history;
  std::vector<Sample> samples;
  double t = 0;
  auto sample_at = [&](double time, const std::vector<double>& state) {
    Sample s;
    s.time_s = time;
    s.shaft_angle_deg = ode.angle_at(time);
    for (int k = 0; k < zo; ++k) {
      s.chamber_pressure_Pa.push_back(state[k]);
      s.chamber_volume_m3.push_back(geometry.at(k, s.shaft_angle_deg).volume_m3);
    }
    s.suction_port_pressure_Pa = state[ode.suction_index()];
    s.delivery_port_pressure_Pa = state[ode.delivery_index()];
    const auto flows = ode.evaluate(time, state.data(), nullptr);
    s.delivery_flow_m3_s = flows.to_delivery_boundary / fluid.density(s.delivery_port_pressure_Pa);
    s.suction_flow_m3_s = flows.from_suction_boundary / fluid.density(s.suction_port_pressure_Pa);
    return s;
  };
  bool converged = false;
  double mean_mass_in = 0, mean_mass_out = 0, mean_lateral = 0, mean_pd = 0;
  std::vector<double> start = y;
  for (int cycle = 0; cycle < options.max_cycles && !converged; ++cycle) {
    samples.clear();
    for (int i = 1; i <= options.samples_per_cycle; ++i) {
      const double time = (cycle + static_cast<double>(i) / options.samples_per_cycle) * cycle_s;
      const auto& state = integrator.advance(time);
      samples.push_back(sample_at(time, state));
    }
    t = (cycle + 1) * cycle_s;
    std::vector<double> end = integrator.advance(t);
    mean_mass_in = (end[ode.integral_index(0)] - start[ode.integral_index(0)]) / cycle_s;
    mean_mass_out = (end[ode.integral_index(1)] - start[ode.integral_index(1)]) / cycle_s;
    mean_lateral = (end[ode.integral_index(2)] - start[ode.integral_index(2)]) / cycle_s;
    mean_pd = (end[ode.integral_index(3)] - start[ode.integral_index(3)]) / cycle_s;
    flow_history.push_back(mean_mass_out);
    pressure_history.push_back(mean_pd);
    r.cycles = cycle + 1;
    const std::size_t n = flow_history.size();
    if (n >= 2) {
      // Converged when the change between cycles, extrapolated over the remaining geometric
      // decay (Aitken), is below the tolerance: a slowly filling delivery volume changes
      // little per cycle long before it has settled.
      auto remaining = [&](const std::vector<double>& h, double scale) {
        const double d2 = h[n - 1] - h[n - 2];
        double ratio = 0;
        if (n >= 3 && std::abs(h[n - 2] - h[n - 3]) > 0) ratio = std::clamp(d2 / (h[n - 2] - h[n - 3]), 0.0, 0.999);
        return std::abs(d2) / (1 - ratio) / scale;
      };
      const double flow_error = remaining(flow_history, std::max(std::abs(mean_mass_out), 1e-12));
      const double pressure_error = remaining(pressure_history, std::max(mean_pd - point.suction_pressure_Pa, 1e5));
      converged = flow_error < options.steady_tolerance && pressure_error < options.steady_tolerance;
      // Orifice load: jump the delivery volume to the extrapolated pressure once the decay
      // ratio has settled (the slow mode of the system).
      if (!converged && point.load_orifice_area_m2 && n >= 4 && n % 3 == 1) {
        const double d1 = pressure_history[n - 2] - pressure_history[n - 3], d2 = pressure_history[n - 1] - pressure_history[n - 2];
        const double ratio = d1 != 0 ? d2 / d1 : 0;
        if (ratio > 0.05 && ratio < 0.98) {
          std::vector<double> jumped = end;
          jumped[ode.delivery_index()] += d2 * ratio / (1 - ratio);
          integrator.reinitialize(t, jumped);
          end = jumped;
        }
      }
    }
    start = end;
  }
  if (!converged)
    throw NumericalError(fmt::format("no periodic steady state after {} outer-rotor revolutions at {} rpm "
                                     "(raise max_cycles or loosen steady_tolerance)",
                                     options.max_cycles, point.speed_rpm));
  const auto stats = integrator.statistics();
  r.revolutions = r.cycles * geometry.period_deg() / 360.0;
  r.steps_per_revolution = stats.steps / r.revolutions;
  r.rhs_per_revolution = stats.rhs_evaluations / r.revolutions;
  r.error_test_failures_per_revolution = stats.error_test_failures / r.revolutions;
  r.jacobians_per_revolution = stats.jacobian_evaluations / r.revolutions;

  const double rho_d = fluid.density(mean_pd), rho_s = fluid.density(point.suction_pressure_Pa);
  r.delivery_flow_lpm = mean_mass_out / rho_d * to_lpm;
  r.suction_flow_lpm = mean_mass_in / rho_s * to_lpm;
  r.lateral_leakage_lpm = mean_lateral / fluid.density(0.5 * (mean_pd + point.suction_pressure_Pa)) * to_lpm;
  r.leakage_flow_lpm = r.theoretical_flow_lpm - r.delivery_flow_lpm;
  r.volumetric_efficiency = r.delivery_flow_lpm / r.theoretical_flow_lpm;
  r.delivery_pressure_mean_bar = (mean_pd - 1e5) / 1e5;
  // Relative to the theoretical mass flow, which is never zero (a closed pump delivers nothing).
  r.mass_balance_error = (mean_mass_in - mean_mass_out) / (q_theoretical * rho_s);

  double pmin = std::numeric_limits<double>::infinity(), pd_lo = pmin, pd_hi = -pmin, q_lo = pmin, q_hi = -pmin;
  int below = 0;
  for (const Sample& s : samples) {
    for (double p : s.chamber_pressure_Pa) pmin = std::min(pmin, p);
    below += s.chamber_pressure_Pa[0] < fluid.properties().saturation_pressure_Pa;
    pd_lo = std::min(pd_lo, s.delivery_port_pressure_Pa), pd_hi = std::max(pd_hi, s.delivery_port_pressure_Pa);
    q_lo = std::min(q_lo, s.delivery_flow_m3_s), q_hi = std::max(q_hi, s.delivery_flow_m3_s);
  }
  r.min_chamber_pressure_bar = (pmin - 1e5) / 1e5;
  r.cavitation_fraction = static_cast<double>(below) / static_cast<double>(samples.size());
  r.ripple_pp_bar = (pd_hi - pd_lo) / 1e5;
  r.flow_ripple_pp_lpm = (q_hi - q_lo) * to_lpm;
  // Spectrum over the last cycle (uniform samples): of the delivery pressure with an orifice
  // load, of the delivery flow at a fixed delivery pressure.
  const std::size_t n = samples.size();
  const bool pressure_signal = point.load_orifice_area_m2.has_value();
  double best = 0;
  for (std::size_t m = 1; m <= std::min<std::size_t>(n / 2, 128); ++m) {
    std::complex<double> sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double v = pressure_signal ? samples[i].delivery_port_pressure_Pa / 1e5 : samples[i].delivery_flow_m3_s * to_lpm;
      sum += v * std::polar(1.0, -2 * pi * static_cast<double>(m * i) / static_cast<double>(n));
    }
    const double amplitude = 2 * std::abs(sum) / static_cast<double>(n);
    const double hz = static_cast<double>(m) / cycle_s;
    r.spectrum.emplace_back(hz, amplitude);
    if (amplitude > best) best = amplitude, r.ripple_frequency_hz = hz;
  }
  for (double v : {r.delivery_flow_lpm, r.suction_flow_lpm, r.lateral_leakage_lpm, r.delivery_pressure_mean_bar,
                   r.ripple_pp_bar, r.flow_ripple_pp_lpm, r.min_chamber_pressure_bar, r.mass_balance_error})
    if (!std::isfinite(v))
      throw NumericalError(fmt::format("non-finite result at {} rpm after {} cycles: refusing to report it",
                                       point.speed_rpm, r.cycles));
  r.last_cycle = std::move(samples);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return r;
}

}  // namespace gerosim::solver
