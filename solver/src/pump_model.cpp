#include "gerosim/solver/pump_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <limits>

#include "gerosim/core/error.hpp"
#include "gerosim/core/ranges.hpp"
#include "gerosim/solver/ode.hpp"
#include "pump_ode.hpp"
#include "rotor_orbit.hpp"

namespace gerosim::solver {

namespace {
constexpr double pi = 3.14159265358979323846;
constexpr double to_lpm = 60000.0;  // m^3/s -> L/min

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError(what);
}
using detail::PumpOde;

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
  if (bearing) bearing->check();
  if (line) line->check();
  require(!micro_motion || bearing.has_value(), "micro-motion needs the outer rotor's journal bearing ([bearing])");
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
  if (model.micro_motion && !(geometry.has_positions() && geometry.has_forces()))
    throw InputError("micro-motion needs a table over outer-rotor positions with force coefficients: "
                     "add [positions] to the case and rebuild it with gerosim-geom build");
  if (model.held_position_m && !model.micro_motion && !geometry.has_positions())
    throw InputError("holding the outer rotor at a displaced position needs a table over outer-rotor positions: "
                     "add [positions] to the case and rebuild it with gerosim-geom build");
  if (model.line && !point.load_orifice_area_m2)
    throw InputError("the delivery line ends at the load orifice: give the operating point a load orifice, not a fixed delivery pressure");
  if (model.radial_leakage && uses_lubrication_columns(model.gap_form) &&
      !geometry.has_lubrication_gaps())
    throw InputError("the table has no lubrication gap columns (format 1.1): rebuild it with this gerosim-geom, or set "
                     "[gaps] model = \"paper\" in the operating file");
  PumpOde ode(geometry, model, point);
  const int zo = geometry.chambers();
  const double cycle_s = geometry.period_deg() / (6 * point.speed_rpm);
  const double q_theoretical = geometry.displacement_m3_per_rev() * point.speed_rpm / 60;
  const Fluid& fluid = ode.fluid();

  std::vector<double> y(ode.size(), 0.0);
  for (int k = 0; k < zo; ++k) y[ode.chamber(k)] = point.suction_pressure_Pa;
  y[ode.suction_index()] = point.suction_pressure_Pa;
  if (point.delivery_pressure_Pa) {
    y[ode.delivery_index()] = *point.delivery_pressure_Pa;
  } else {  // start from the pressure the theoretical flow would need through the load orifice
    const double rho = fluid.density(point.suction_pressure_Pa);
    const double v = q_theoretical / (model.load_discharge_coefficient * *point.load_orifice_area_m2);
    // Leakage holds a nearly closed orifice far below that estimate (a dead-headed pump): start
    // no higher than the top of the pressure range, where the integrator still takes steps.
    y[ode.delivery_index()] = point.suction_pressure_Pa + std::min(0.5 * rho * v * v, ranges::pressure_bar.hi * 1e5);
  }
  if (const DeliveryLine* line = ode.line()) {  // start at the steady flow of the theoretical delivery
    const double p_end = y[ode.delivery_index()];
    line->steady_state(q_theoretical, p_end, y.data() + ode.line_index());
    y[ode.delivery_index()] = p_end + line->poiseuille_drop_Pa(q_theoretical);
  }
  // A pump held between fixed port pressures remembers nothing but its chamber pressures, and a
  // chamber forgets its start as soon as it opens to a port (in a fraction of a degree): started
  // one chamber pitch before the cycle, the first cycle is then the periodic one, and a second
  // one only confirms it (the check below). A line or an inlet restriction carry slower modes:
  // they start at the cycle and converge on the cycle means. A moving rotor's centre is accepted
  // when its change over a cycle, divided by (1 - its decay per cycle), is within the tolerance
  // (1 nm, or the tolerance times the bearing's clearance). The decay has no closed form: it is
  // measured, as the ratio of the last two cycles' mismatches, or, for the first cycle, from the
  // pre-roll (below).
  const bool fixed_pressures = point.delivery_pressure_Pa && !point.inlet_orifice_area_m2 && !ode.line();
  // A delivery volume behind a load orifice (no line, no inlet restriction, the rotor held) adds
  // one memory, of time constant tau = C R: C the compliance of the volume and of the chambers
  // that may open to it, R = 2 (pd - ps) / Q the resistance of the turbulent orifice (its
  // laminar law and the leakage only make it faster). Such a run starts 10 tau before the cycle
  // (tau estimated from the start: the theoretical flow and the pressure it needs, an upper
  // bound, and the compliance at the suction pressure, the softest), which leaves e^-10 of the
  // start's error, and is accepted like the pump between fixed pressures when its pressures end
  // within the tolerance times (1 - e^(-T/tau)) of where they began: an error that decays by that
  // ratio per cycle then has less than the tolerance left, at the start and after (G78 at 1000
  // rpm: tau = T/48, 1.37 shaft revolutions instead of 3.43). A start longer than 1.5 cycles
  // (a slow delivery volume) is not worth it: then the cycle means decide.
  bool orifice_node = !point.delivery_pressure_Pa && point.load_orifice_area_m2 && !point.inlet_orifice_area_m2 && !ode.line();
  // The compliance of the delivery volume and of the chambers that may open to it (each at its
  // largest volume), at a pressure: the C of the delivery side's time constant.
  double chamber_volumes_m3 = 0;
  if (orifice_node || ode.line())
    for (int k = 0; k < zo; ++k) {
      double largest = 0;
      for (int i = 0; i < 64; ++i) largest = std::max(largest, geometry.at(k, geometry.period_deg() * i / 64).volume_m3);
      chamber_volumes_m3 += largest;
    }
  auto delivery_side_compliance = [&](double pressure_Pa) {
    return (model.delivery_port_volume_m3 + chamber_volumes_m3) / fluid.bulk_modulus(pressure_Pa);
  };
  // The time constant C R of the delivery side's mean pressure behind the load orifice, estimated
  // at the start (an upper bound, see above), with the compliance of what lies before it.
  auto delivery_time_constant = [&](double compliance_m3_per_Pa) {
    return compliance_m3_per_Pa * 2 * (y[ode.delivery_index()] - point.suction_pressure_Pa) / std::max(q_theoretical, 1e-15);
  };
  const double pitch_s = cycle_s / zo;
  double t_start = fixed_pressures && !ode.moving() ? -pitch_s : 0.0;
  if (orifice_node) {
    const double tau = delivery_time_constant(delivery_side_compliance(point.suction_pressure_Pa));
    const double start = std::max(pitch_s, 10 * tau);
    orifice_node = start <= 1.5 * cycle_s;
    if (orifice_node) t_start = -start;
  }
  // A moving rotor's centre starts at the bearing's steady position under the guessed pressures,
  // micrometres from its orbit (G78 at 1000 rpm: 1.6 um), and approaches it by a factor of about
  // 0.3 per chamber pitch, turning as it goes. Its orbit repeats every pitch (the chambers are
  // alike to far below the tolerance), so the centre sampled at the pitches' ends converges on
  // one point, by a linear 2 x 2 map once near it: fitted from the last three differences, the
  // rest of the approach is summed and jumped over, and the map's spectral radius to the power
  // z_o is the first cycle's decay. Six pitches before the cycle, the jump after the fifth
  // (after the fourth it is still too far for a linear map: 0.6-5.7 tolerances left instead of
  // 0.08-0.35 at 300, 1000 and 3000 rpm), and the first cycle is accepted: 2.0 instead of 2.55
  // shaft revolutions. Where the differences do not decay like one map (chambers that differ,
  // a slow mode), there is no jump and the decay is measured over two cycles as before.
  int rotor_pitches = 0;
  if (ode.moving() && (fixed_pressures || orifice_node)) {
    rotor_pitches = std::max(6, static_cast<int>(std::ceil(-t_start / pitch_s - 1e-9)));
    if (fixed_pressures || rotor_pitches * pitch_s <= 1.5 * cycle_s) t_start = -rotor_pitches * pitch_s;
    else rotor_pitches = 0;
  }
  // With a delivery line the run is accepted on its cycle means, two consecutive cycles agreeing
  // (its pressures do not repeat to the tolerance at a single instant: the line's integration
  // noise is of that size). The first cycle is then wasted when it starts far from the periodic
  // state, and at the start the mean delivery pressure is off by the leakage (the guess assumes
  // the theoretical flow: G78 at 1000 rpm starts at 57 bar and settles at 40). That error decays
  // by the mean pressure's time constant C R, nearly alone after a few pitches: the pitch means
  // (a pitch is one period of the flow ripple) then fall geometrically, and their Aitken limit
  // gives the error at the pitch's end, which is taken off the delivery port and the line's
  // pressures. So the run starts before the cycle, by enough pitches for e^-9 of the guess's
  // error (at most 1.25 cycles), jumping wherever the last three ratios of the pitch means agree
  // (G78 at 1000 rpm: once, after five pitches, from 94 kPa above the periodic state to 1 kPa;
  // 3.71 shaft revolutions instead of 4.57). Jumps that miss only cost cycles: the acceptance
  // is the same.
  int line_pitches = 0;
  if (const DeliveryLine* line = ode.line(); line && !point.inlet_orifice_area_m2) {
    const double tau = delivery_time_constant(delivery_side_compliance(point.suction_pressure_Pa) +
                                              line->compliance_m3_per_Pa(point.suction_pressure_Pa));
    line_pitches = std::clamp(static_cast<int>(std::ceil(9 * tau / pitch_s)), 3, zo + zo / 4);
    t_start = -line_pitches * pitch_s;
  }
  // A chamber open to the delivery at the start begins at its pressure (the periodic state is
  // near it), the others at the suction's.
  for (int k = 0; k < zo; ++k) {
    const GeometryModel::At at = geometry.at(k, ode.angle_at(t_start));
    if (at.area_m2[1] > at.area_m2[0]) y[ode.chamber(k)] = y[ode.delivery_index()];
  }
  if (ode.moving()) {
    const Vec centre = steady_start(geometry, *ode.bearing(), point.suction_pressure_Pa, y[ode.delivery_index()],
                                    ode.outer_speed(), fluid.viscosity());
    y[ode.position_index()] = centre[0], y[ode.position_index() + 1] = centre[1];
  }
  IntegratorOptions io;
  io.relative_tolerance = options.relative_tolerance;
  io.absolute_tolerance.assign(ode.size(), 1.0);  // 1 Pa on pressures
  io.band_half_width = ode.band();
  if (ode.moving()) io.absolute_tolerance[ode.position_index()] = io.absolute_tolerance[ode.position_index() + 1] = 1e-10;
  if (const DeliveryLine* line = ode.line())
    for (std::size_t i = 0; i < line->size(); ++i) {
      const std::size_t part = i % DeliveryLine::states_per_segment;
      // 1 Pa on the line's pressures (its stored volume enters the mass balance), 1e-6 of the
      // mean flow on its flows, 0.1 mm/s on the two fast friction states and 0.01 mm/s on the
      // slow one (velocities of the order of 1 m/s times Trikha's m_j). These are set by the
      // acceptance: a load orifice turns a relative flow error into twice that in pressure, and
      // the run is accepted on its cycle-mean pressure to steady_tolerance (1e-5). With 1e-4 on
      // the flows the means wandered by 20 Pa from cycle to cycle, with 1 mm/s on the friction
      // states by 8-15 Pa, with 0.3 mm/s by up to 5 Pa (G78 at 300 rpm, 6 bar: 5.2 Pa of
      // tolerance), and the acceptance came by chance: 3.86 or 7.29 shaft revolutions on two
      // tables that differ by round-off. The slow state (decay 26.4 x 4 nu / D^2: 41 ms here,
      // a sixth of a cycle at 300 rpm) carries its error from cycle to cycle; the fast ones
      // (0.14 and 5 ms) forget theirs. With these both tables, and both scaled by 1 + 1e-12,
      // take the same revolutions at every speed from 200 to 3000 rpm (2.71 at 200 and 300 rpm);
      // 0.03 mm/s on all three does too at 10-20 % more right-hand sides (the Newton
      // iterations), 0.3 and 0.01 mm/s does not at 200 rpm.
      io.absolute_tolerance[ode.line_index() + i] = part == 0   ? 1e-6 * std::max(q_theoretical, 1e-9)
                                                    : part == 4 ? 1.0
                                                    : part == 3 ? 1e-5
                                                                : 1e-4;
    }
  const double mass_per_cycle = std::max(q_theoretical * cycle_s * fluid.density(1e5), 1e-12);
  const std::array<double, PumpOde::integral_count> integral_tolerance = {
      1e-8 * mass_per_cycle, 1e-8 * mass_per_cycle, 1e-8 * mass_per_cycle, 1e-6 * cycle_s * 1e5, 1e-8 * mass_per_cycle};
  if (ode.quadrature_size() > 0)
    io.quadrature_absolute_tolerance.assign(integral_tolerance.begin(), integral_tolerance.end());
  else
    for (int i = 0; i < PumpOde::integral_count; ++i)
      io.absolute_tolerance[ode.integral_index(i)] = integral_tolerance[static_cast<std::size_t>(i)];
  io.max_step = cycle_s / (4.0 * zo);  // never step over a port event
  CvodeIntegrator integrator(ode, t_start, y, io);
  double first_cycle_decay = 1.0;  // of the rotor's centre: unknown unless its pre-roll measures it
  if (line_pitches > 0) {
    std::vector<double> means;  // of the delivery pressure per pitch, since the start or the last jump
    double integral = ode.integrals(y, integrator)[3];
    for (int k = 1; k <= line_pitches; ++k) {
      const double tk = k == line_pitches ? 0.0 : t_start + k * pitch_s;
      y = integrator.advance(tk);
      const double integral_now = ode.integrals(y, integrator)[3];
      means.push_back((integral_now - integral) / pitch_s);
      integral = integral_now;
      const std::size_t n = means.size();
      if (n < 5) continue;
      const double d0 = means[n - 4] - means[n - 5], d1 = means[n - 3] - means[n - 4], d2 = means[n - 2] - means[n - 3],
                   d3 = means[n - 1] - means[n - 2];
      const double r0 = d1 / d0, r1 = d2 / d1, r2 = d3 / d2;
      if (!(r2 > 0.02 && r2 < 0.9 && std::abs(r2 - r1) < 0.15 * r2 && std::abs(r1 - r0) < 0.15 * r2))
        continue;  // not one geometric mode (yet)
      // Aitken's limit of the means, and the error at the pitch's end of a mode decaying by r2 per pitch.
      const double limit = means[n - 1] + d3 * r2 / (1 - r2), decay = -std::log(r2);
      const double error_Pa = (means[n - 1] - limit) * decay / std::expm1(decay);
      if (std::abs(error_Pa) < options.steady_tolerance * std::max(limit - point.suction_pressure_Pa, 1e5)) continue;
      // Along the mode: the orifice's flow follows the pressure (turbulent: dq / q = dp / 2 (p - p_s)),
      // and with it the line's flows and its Hagen-Poiseuille gradient.
      const DeliveryLine& line = *ode.line();
      const double p_end = line.outlet_pressure(y.data() + ode.line_index());
      const double q_end = y[ode.line_index() + line.size() - DeliveryLine::states_per_segment];
      const double dq = p_end > point.suction_pressure_Pa ? -error_Pa * q_end / (2 * (p_end - point.suction_pressure_Pa)) : 0.0;
      y[ode.delivery_index()] -= error_Pa;
      line.shift_steady(-error_Pa, dq, y.data() + ode.line_index());
      integrator.reinitialize(tk, y);
      means.clear();
    }
  } else if (rotor_pitches > 0) {
    std::vector<Vec> centres{{y[ode.position_index()], y[ode.position_index() + 1]}};
    auto difference = [&](std::size_t j) {
      return Vec{centres[j + 1][0] - centres[j][0], centres[j + 1][1] - centres[j][1]};
    };
    for (int k = 1; k <= rotor_pitches; ++k) {
      const double tk = k == rotor_pitches ? 0.0 : t_start + k * pitch_s;
      y = integrator.advance(tk);
      centres.push_back({y[ode.position_index()], y[ode.position_index() + 1]});
      if (k != rotor_pitches - 1) continue;
      const std::size_t n = centres.size();
      const auto e = extrapolate_pitch_samples(difference(n - 4), difference(n - 3), difference(n - 2));
      if (!e) continue;
      y[ode.position_index()] += e->step[0], y[ode.position_index() + 1] += e->step[1];
      integrator.reinitialize(tk, y);
      first_cycle_decay = std::pow(e->per_pitch, zo);
    }
  } else if (t_start < 0) {
    y = integrator.advance(0.0);
  }

  Result r;
  r.point = point;
  r.theoretical_flow_lpm = q_theoretical * to_lpm;
  std::vector<double> flow_history, pressure_history;
  std::vector<Sample> samples;
  std::vector<std::pair<double, std::vector<double>>> states;
  double t = 0;
  auto sample_at = [&](double time, const std::vector<double>& state) {
    Sample s;
    s.time_s = time;
    s.shaft_angle_deg = ode.angle_at(time);
    s.suction_port_pressure_Pa = state[ode.suction_index()];
    s.delivery_port_pressure_Pa = state[ode.delivery_index()];
    const auto flows = ode.evaluate(time, state.data(), nullptr, true);
    // Volumes and tip gaps at the rotor's actual position (it moves with micro-motion).
    for (int k = 0; k < zo; ++k) {
      const GeometryModel::At at = geometry.at(k, s.shaft_angle_deg, flows.centre[0], flows.centre[1]);
      s.chamber_pressure_Pa.push_back(state[ode.chamber(k)]);
      s.chamber_volume_m3.push_back(at.volume_m3);
      s.mean_gap_height_m += at.gap_height_m / zo;
    }
    s.delivery_flow_m3_s = flows.to_delivery_boundary / fluid.density(s.delivery_port_pressure_Pa);
    s.suction_flow_m3_s = flows.from_suction_boundary / fluid.density(s.suction_port_pressure_Pa);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (geometry.has_forces()) {
      s.inner_force_N = flows.inner_force, s.outer_force_N = flows.outer_force;
      s.inner_torque_Nm = flows.inner_torque, s.outer_torque_Nm = flows.outer_torque;
      // Power balance of rigid rotors: omega_i T_shaft + omega_i T_inner + omega_o T_outer = 0.
      s.hydraulic_torque_Nm = -(flows.inner_torque + flows.outer_torque * geometry.inner_teeth() / zo);
    } else {
      s.inner_force_N = s.outer_force_N = {nan, nan};
      s.inner_torque_Nm = s.outer_torque_Nm = s.hydraulic_torque_Nm = nan;
    }
    if (const JournalBearing* bearing = ode.bearing(); bearing && geometry.has_forces()) {
      const Vec film{-flows.outer_force[0], -flows.outer_force[1]};
      s.outer_centre_m = ode.moving() ? flows.centre : bearing->steady_position(film, ode.outer_speed(), fluid.viscosity());
      s.bearing = bearing->state(s.outer_centre_m, flows.centre_velocity, ode.outer_speed(), fluid.viscosity());
    }
    s.sensor_pressure_Pa = ode.line() ? ode.line()->sensor_pressure(s.delivery_port_pressure_Pa, state.data() + ode.line_index()) : nan;
    if (const FaceFilms* films = ode.films()) {
      const FaceFilms::Loads l = films->loads(s.shaft_angle_deg, s.chamber_pressure_Pa.data(), s.suction_port_pressure_Pa,
                                              s.delivery_port_pressure_Pa, point.suction_pressure_Pa, ode.omega());
      s.axial_force_N = l.axial_force_N, s.face_drag_inner_Nm = l.drag_inner_Nm, s.face_drag_outer_Nm = l.drag_outer_Nm;
    }
    return s;
  };
  bool converged = false;
  double mean_mass_in = 0, mean_mass_out = 0, mean_lateral = 0, mean_pd = 0;
  std::array<double, PumpOde::integral_count> start = ode.integrals(y, integrator);
  double mean_drain = 0;
  // Periodicity of the pressures (chambers, ports): how far a cycle may end from where it began.
  const double periodic_Pa = options.steady_tolerance * std::max(y[ode.delivery_index()] - point.suction_pressure_Pa, 1e5);
  std::vector<double> cycle_start = y;
  double previous_mismatch = 0;  // the last cycle's, in tolerances (a moving rotor's decay)
  for (int cycle = 0; cycle < options.max_cycles && !converged; ++cycle) {
    // The states of this cycle's output times; only the last cycle's become samples (with
    // loads and the bearing's quasi-static position each), once it is known to be the last.
    states.clear();
    for (int i = 1; i <= options.samples_per_cycle; ++i) {
      const double time = (cycle + static_cast<double>(i) / options.samples_per_cycle) * cycle_s;
      states.emplace_back(time, integrator.advance(time));
    }
    t = (cycle + 1) * cycle_s;
    std::vector<double> end = integrator.advance(t);
    const std::array<double, PumpOde::integral_count> integral = ode.integrals(end, integrator);
    mean_drain = (integral[4] - start[4]) / cycle_s;
    mean_mass_in = (integral[0] - start[0]) / cycle_s;
    mean_mass_out = (integral[1] - start[1]) / cycle_s;
    mean_lateral = (integral[2] - start[2]) / cycle_s;
    mean_pd = (integral[3] - start[3]) / cycle_s;
    flow_history.push_back(mean_mass_out);
    pressure_history.push_back(mean_pd);
    r.cycles = cycle + 1;
    if (fixed_pressures || orifice_node) {  // the cycle ended where it began: the next one would repeat it
      double mismatch = std::max(std::abs(end[ode.suction_index()] - cycle_start[ode.suction_index()]),
                                 std::abs(end[ode.delivery_index()] - cycle_start[ode.delivery_index()]));
      for (int k = 0; k < zo; ++k) mismatch = std::max(mismatch, std::abs(end[ode.chamber(k)] - cycle_start[ode.chamber(k)]));
      mismatch /= periodic_Pa;  // in tolerances from here
      double decay = 0;  // of an error in the delivery volume or the rotor's position, per cycle
      if (ode.moving()) {
        const double position_tolerance_m = std::max(options.steady_tolerance * (model.bearing ? model.bearing->clearance_m : 0.0), 1e-9);
        for (int i = 0; i < 2; ++i)
          mismatch = std::max(mismatch, std::abs(end[ode.position_index() + i] - cycle_start[ode.position_index() + i]) / position_tolerance_m);
        decay = previous_mismatch > 0 ? std::min(mismatch / previous_mismatch, 1.0) : first_cycle_decay;
        previous_mismatch = mismatch;
      }
      if (orifice_node) {
        const double flow_m3_s = mean_mass_out / fluid.density(mean_pd);
        const double compliance = delivery_side_compliance(mean_pd);
        const double resistance = 2 * std::max(mean_pd - point.suction_pressure_Pa, 0.0) / std::max(flow_m3_s, 1e-15);
        decay = std::max(decay, compliance * resistance > 0 ? std::exp(-cycle_s / (compliance * resistance)) : 0.0);
      }
      converged = mismatch < 1 - decay;
      cycle_start = end;
    }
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
      converged = converged || (flow_error < options.steady_tolerance && pressure_error < options.steady_tolerance);
      // Orifice load: jump the delivery volume to the extrapolated pressure once the decay
      // ratio has settled (the slow mode of the system).
      if (!converged && point.load_orifice_area_m2 && n >= 4 && n % 3 == 1) {
        const double d1 = pressure_history[n - 2] - pressure_history[n - 3], d2 = pressure_history[n - 1] - pressure_history[n - 2];
        const double ratio = d1 != 0 ? d2 / d1 : 0;
        if (ratio > 0.05 && ratio < 0.98) {
          std::vector<double> jumped = end;
          const double jump = d2 * ratio / (1 - ratio);
          jumped[ode.delivery_index()] += jump;
          if (const DeliveryLine* line = ode.line())  // the line's pressures follow the port's
            for (std::size_t i = DeliveryLine::states_per_segment - 1; i < line->size(); i += DeliveryLine::states_per_segment)
              jumped[ode.line_index() + i] += jump;
          integrator.reinitialize(t, jumped);
          end = jumped;
        }
      }
    }
    start = integral;
  }
  if (!converged)
    throw NumericalError(fmt::format("no periodic steady state after {} outer-rotor revolutions at {} rpm "
                                     "(raise max_cycles or loosen steady_tolerance)",
                                     options.max_cycles, point.speed_rpm));
  for (const auto& [time, state] : states) samples.push_back(sample_at(time, state));
  const auto stats = integrator.statistics();
  r.revolutions = (r.cycles - t_start / cycle_s) * geometry.period_deg() / 360.0;
  r.steps_per_revolution = stats.steps / r.revolutions;
  r.rhs_per_revolution = stats.rhs_evaluations / r.revolutions;
  r.error_test_failures_per_revolution = stats.error_test_failures / r.revolutions;
  r.jacobians_per_revolution = stats.jacobian_evaluations / r.revolutions;

  const double rho_d = fluid.density(mean_pd), rho_s = fluid.density(point.suction_pressure_Pa);
  r.delivery_flow_lpm = mean_mass_out / rho_d * to_lpm;
  r.suction_flow_lpm = mean_mass_in / rho_s * to_lpm;
  r.lateral_leakage_lpm = mean_lateral / fluid.density(0.5 * (mean_pd + point.suction_pressure_Pa)) * to_lpm;
  // A displaced outer rotor changes the displacement (-0.3 % at 14 um on G78): the flows are
  // measured against the displacement at the rotor's cycle-mean position.
  std::array<double, 2> mean_position{};
  if (ode.moving()) {
    for (const Sample& s : samples)
      for (int i = 0; i < 2; ++i) mean_position[static_cast<std::size_t>(i)] += s.outer_centre_m[static_cast<std::size_t>(i)] / samples.size();
  } else if (model.held_position_m) {
    mean_position = *model.held_position_m;
  }
  const double displacement = geometry.displacement_m3_per_rev(mean_position[0], mean_position[1]);
  r.displacement_cm3_per_rev = displacement * 1e6;
  r.mean_outer_position_um = {mean_position[0] * 1e6, mean_position[1] * 1e6};
  r.theoretical_flow_lpm = displacement * point.speed_rpm / 60 * to_lpm;
  r.leakage_flow_lpm = r.theoretical_flow_lpm - r.delivery_flow_lpm;
  r.volumetric_efficiency = r.delivery_flow_lpm / r.theoretical_flow_lpm;
  r.delivery_pressure_mean_bar = (mean_pd - 1e5) / 1e5;
  // Relative to the theoretical mass flow, which is never zero (a closed pump delivers nothing).
  r.drain_flow_lpm = mean_drain / fluid.density(point.suction_pressure_Pa) * to_lpm;
  r.mass_balance_error = (mean_mass_in - mean_mass_out - mean_drain) / (q_theoretical * rho_s);

  double pmin = std::numeric_limits<double>::infinity(), pmax = -pmin, pd_lo = pmin, pd_hi = -pmin, q_lo = pmin, q_hi = -pmin;
  int cavitating = 0;
  for (const Sample& s : samples) {
    double most = 0;
    for (double p : s.chamber_pressure_Pa)
      pmin = std::min(pmin, p), pmax = std::max(pmax, p), most = std::max(most, fluid.gas_volume_fraction(p));
    r.max_gas_fraction = std::max(r.max_gas_fraction, most);
    cavitating += most > 0.01;
    pd_lo = std::min(pd_lo, s.delivery_port_pressure_Pa), pd_hi = std::max(pd_hi, s.delivery_port_pressure_Pa);
    q_lo = std::min(q_lo, s.delivery_flow_m3_s), q_hi = std::max(q_hi, s.delivery_flow_m3_s);
  }
  r.min_chamber_pressure_bar = (pmin - 1e5) / 1e5;
  r.max_chamber_pressure_bar = (pmax - 1e5) / 1e5;
  for (const Sample& s : samples) r.mean_tip_gap_um += s.mean_gap_height_m * 1e6 / samples.size();
  if (geometry.has_forces()) {
    r.forces = true;
    double t_lo = std::numeric_limits<double>::infinity(), t_hi = -t_lo;
    for (const Sample& s : samples) {
      const double shaft = std::hypot(s.inner_force_N[0], s.inner_force_N[1]), outer = std::hypot(s.outer_force_N[0], s.outer_force_N[1]);
      r.hydraulic_torque_mean_Nm += s.hydraulic_torque_Nm / samples.size();
      r.shaft_bearing_load_mean_N += shaft / samples.size();
      r.outer_rotor_load_mean_N += outer / samples.size();
      r.shaft_bearing_load_max_N = std::max(r.shaft_bearing_load_max_N, shaft);
      r.outer_rotor_load_max_N = std::max(r.outer_rotor_load_max_N, outer);
      t_lo = std::min(t_lo, s.hydraulic_torque_Nm), t_hi = std::max(t_hi, s.hydraulic_torque_Nm);
    }
    r.hydraulic_torque_pp_Nm = t_hi - t_lo;
  }
  if (ode.bearing() && geometry.has_forces()) {
    r.bearing = true;
    r.min_film_thickness_um = std::numeric_limits<double>::infinity();
    for (const Sample& s : samples) {
      r.min_film_thickness_um = std::min(r.min_film_thickness_um, s.bearing.min_film_m * 1e6);
      r.max_eccentricity_ratio = std::max(r.max_eccentricity_ratio, s.bearing.eccentricity_ratio);
      r.bearing_friction_torque_mean_Nm += s.bearing.friction_torque_Nm / samples.size();
      r.orbit_max_displacement_um = std::max(r.orbit_max_displacement_um, std::hypot(s.outer_centre_m[0], s.outer_centre_m[1]) * 1e6);
    }
  }
  if (ode.line()) {
    r.line = true;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Sample& s : samples) {
      r.sensor_pressure_mean_bar += (s.sensor_pressure_Pa - 1e5) / 1e5 / samples.size();
      lo = std::min(lo, s.sensor_pressure_Pa), hi = std::max(hi, s.sensor_pressure_Pa);
    }
    r.sensor_ripple_pp_bar = (hi - lo) / 1e5;
  }
  r.cavitating_share = static_cast<double>(cavitating) / static_cast<double>(samples.size());
  // Shaft torque and efficiencies (docs/theory-solver.md, "Friction and efficiency"): the
  // hydraulic torque plus every friction torque, each brought to the shaft by power balance.
  {
    const double omega = ode.omega(), gear = static_cast<double>(geometry.inner_teeth()) / zo;
    Friction& f = r.friction;
    for (const Sample& s : samples) {
      f.face_drag_inner_Nm += s.face_drag_inner_Nm / samples.size();
      f.face_drag_outer_Nm += s.face_drag_outer_Nm * gear / samples.size();
      r.axial_force_mean_N += s.axial_force_N / samples.size();
      r.axial_force_max_N = std::max(r.axial_force_max_N, std::abs(s.axial_force_N));
    }
    f.bearing_Nm = r.bearing ? r.bearing_friction_torque_mean_Nm * gear : 0.0;
    f.tip_drag_Nm = model.radial_leakage ? fluid.viscosity() * omega * geometry.tip_drag_m3() : 0.0;
    f.seals_Nm = model.seal_drag_Nm + model.seal_drag_Nm_per_krpm * point.speed_rpm / 1000;
    r.friction_torque_Nm = f.face_drag_inner_Nm + f.face_drag_outer_Nm + f.bearing_Nm + f.tip_drag_Nm + f.seals_Nm;
    const double dp = mean_pd - point.suction_pressure_Pa;
    r.hydraulic_power_W = r.delivery_flow_lpm / to_lpm * dp;
    if (geometry.has_forces()) {
      r.shaft_torque_Nm = r.hydraulic_torque_mean_Nm + r.friction_torque_Nm;
      r.shaft_power_W = r.shaft_torque_Nm * omega;
      // Against the ideal torque dp V / 2 pi: eta_total = eta_v eta_hm exactly.
      r.hydromechanical_efficiency = dp * r.displacement_cm3_per_rev * 1e-6 / (2 * pi) / r.shaft_torque_Nm;
      r.total_efficiency = r.volumetric_efficiency * r.hydromechanical_efficiency;
    }
  }
  r.ripple_pp_bar = (pd_hi - pd_lo) / 1e5;
  r.flow_ripple_pp_lpm = (q_hi - q_lo) * to_lpm;
  // Spectrum over the last cycle (uniform samples): of the delivery pressure with an orifice
  // load, of the delivery flow at a fixed delivery pressure.
  const std::size_t n = samples.size();
  const bool pressure_signal = point.load_orifice_area_m2.has_value();
  // Up to the stated frequency: by default 10 pump harmonics (z_i per shaft revolution) or the
  // line's first four quarter-wave modes, (2k - 1) c / 4 L, whichever is higher.
  const double shaft_hz = point.speed_rpm / 60;
  double fmax = options.spectrum_max_hz;
  if (!(fmax > 0)) {
    fmax = 10 * geometry.inner_teeth() * shaft_hz;
    if (ode.line()) fmax = std::max(fmax, 7 * ode.line()->wave_speed_m_s(mean_pd) / (4 * ode.line()->parameters().length_m));
  }
  r.spectrum_max_hz = fmax;
  const std::size_t bins = std::min<std::size_t>(n / 2, static_cast<std::size_t>(std::floor(fmax * cycle_s + 1e-9)));
  double best = 0;
  for (std::size_t m = 1; m <= bins; ++m) {
    std::complex<double> sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double v = !pressure_signal ? samples[i].delivery_flow_m3_s * to_lpm
                       : ode.line()     ? samples[i].sensor_pressure_Pa / 1e5
                                        : samples[i].delivery_port_pressure_Pa / 1e5;
      sum += v * std::polar(1.0, -2 * pi * static_cast<double>(m * i) / static_cast<double>(n));
    }
    const double amplitude = 2 * std::abs(sum) / static_cast<double>(n);
    const double hz = static_cast<double>(m) / cycle_s;
    r.spectrum.emplace_back(hz, amplitude);
    if (amplitude > best) best = amplitude, r.ripple_frequency_hz = hz;
  }
  for (double v : {r.delivery_flow_lpm, r.suction_flow_lpm, r.lateral_leakage_lpm, r.delivery_pressure_mean_bar,
                   r.ripple_pp_bar, r.flow_ripple_pp_lpm, r.min_chamber_pressure_bar, r.mass_balance_error,
                   r.hydraulic_torque_mean_Nm, r.shaft_bearing_load_max_N, r.min_film_thickness_um, r.sensor_ripple_pp_bar})
    if (!std::isfinite(v))
      throw NumericalError(fmt::format("non-finite result at {} rpm after {} cycles: refusing to report it",
                                       point.speed_rpm, r.cycles));
  // Results outside physical bounds are failures, not outputs (docs/theory-solver.md): the
  // likely cause is named so that the user looks at the geometry, not at the solver.
  const double q_th = r.theoretical_flow_lpm;
  if (std::abs(r.mass_balance_error) > 1e-3)
    throw NumericalError(fmt::format("at {} rpm the mass balance is off by {:.3g} of the theoretical flow (suction "
                                     "{:.4g}, delivery {:.4g} L/min): not a physical solution; tighten the solver "
                                     "tolerances or check the table's gaps and ports",
                                     point.speed_rpm, r.mass_balance_error, r.suction_flow_lpm, r.delivery_flow_lpm));
  if (r.delivery_flow_lpm > 1.02 * q_th || r.delivery_flow_lpm < -q_th)
    throw NumericalError(fmt::format(
        "at {} rpm the delivery flow {:.4g} L/min is {:.3g} times the kinematic flow {:.4g} L/min: no pump does that; "
        "the ports probably connect to the same chambers (suction and delivery overlapping or swapped against the "
        "rotation) or a port lies outside the rotors: run gerosim-geom audit on the case",
        point.speed_rpm, r.delivery_flow_lpm, r.delivery_flow_lpm / q_th, q_th));
  if (r.min_chamber_pressure_bar < -1.0)
    throw NumericalError(fmt::format("at {} rpm a chamber pressure reaches {:.4g} bar gauge, below absolute zero: "
                                     "the fluid model left its range",
                                     point.speed_rpm, r.min_chamber_pressure_bar));
  r.last_cycle = std::move(samples);
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return r;
}

MicroMotionRun solve_micro_motion(const GeometryModel& geometry, const ModelParameters& model, const OperatingPoint& point,
                                  const SolveOptions& options) {
  if (!model.micro_motion) throw InputError("solve_micro_motion: the model does not move the outer rotor (micro_motion = false)");
  MicroMotionRun run;
  run.moving = solve(geometry, model, point, options);
  ModelParameters held = model;
  held.micro_motion = false;
  held.held_position_m.reset();
  run.nominal = solve(geometry, held, point, options);
  std::array<double, 2> settled{};
  for (const Sample& s : run.nominal.last_cycle)
    for (std::size_t i = 0; i < 2; ++i) settled[i] += s.outer_centre_m[i] / static_cast<double>(run.nominal.last_cycle.size());
  held.held_position_m = settled;
  run.settled = solve(geometry, held, point, options);
  return run;
}

}  // namespace gerosim::solver
