#pragma once
// The steady-periodic driver of solve() (pump_model.cpp): where the run starts, the pre-roll to
// the first cycle, and cycle after cycle until the memories (memories.hpp) and the cycle means
// agree that the last one is periodic.
#include <memory>
#include <utility>
#include <vector>

#include "memory.hpp"
#include "run_context.hpp"

namespace gerosim::solver::steady {

/// How early the run starts and which memories judge it.
struct StartPlan {
  double t_start = 0;                           ///< s before the cycle (<= 0)
  std::unique_ptr<DeliverySide> delivery_side;  ///< behind a load orifice or a line
  std::vector<std::unique_ptr<Memory>> memories;  ///< judged at every cycle's end, in this order
  /// Whether the state is checked for periodicity at one instant (pumps between held pressures
  /// or behind a fast delivery volume); otherwise the cycle means decide alone.
  bool periodic_state = false;
  Memory* pre_roller = nullptr;  ///< integrates the pre-roll (else a plain advance to t = 0)
};

/// The plan for a run starting from `y` (its delivery pressure is the start's guess).
StartPlan plan_start(const RunContext& run, const std::vector<double>& y);

/// Converged on the cycle means of delivery mass flow and pressure: their change between
/// cycles, extrapolated over the remaining geometric decay (Aitken), below the tolerance. With a
/// load orifice it also jumps the delivery volume to the extrapolated pressure once the decay
/// ratio has settled (every third cycle).
class CycleMeans {
public:
  explicit CycleMeans(const RunContext& run) : run_(run) {}
  void record(double mean_mass_out_kg_s, double mean_delivery_Pa);
  /// `settled_already`, or the means' extrapolated change within the tolerance.
  bool settled(bool settled_already) const;
  /// With a load orifice: the jump of `end` (the state at t) along the slow mode, if its ratio
  /// lies in (0.05, 0.98); the integrator restarts there.
  void jump_along_slow_mode(std::vector<double>& end, double t, CvodeIntegrator& integrator) const;
  /// |h_n - h_(n-1)| / (1 - ratio) / scale: the change left of a history decaying geometrically.
  static double remaining(const std::vector<double>& history, double scale);

private:
  const RunContext& run_;
  std::vector<double> flow_history_, pressure_history_;
};

/// The last, periodic cycle: its states at the output times and its means.
struct PeriodicCycle {
  std::vector<std::pair<double, std::vector<double>>> states;
  int cycles = 0;  ///< outer-rotor revolutions after the start
  double mean_mass_in = 0, mean_mass_out = 0, mean_lateral = 0, mean_drain = 0;  ///< kg/s
  double mean_delivery_Pa = 0;
};

/// From the state `y` at t = 0, cycles until periodic; throws NumericalError after max_cycles.
PeriodicCycle integrate_to_periodic(const RunContext& run, StartPlan& plan, CvodeIntegrator& integrator,
                                    std::vector<double> y);

}  // namespace gerosim::solver::steady
