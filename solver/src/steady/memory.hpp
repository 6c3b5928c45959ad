#pragma once
// A memory of the pump: a part of its state that forgets its start slowly (chamber pressures
// between held ports, a delivery volume behind an orifice, a delivery line, a moving rotor).
// The steady-periodic driver (steady_periodic.hpp) asks each one how early the run must start,
// lets one of them integrate the approach to the first cycle, and asks each at every cycle's end
// how far from periodic the state still is. A new memory (a thermal node, an axial float) is one
// more class here, not another branch in the driver.
#include <vector>

#include "gerosim/solver/ode.hpp"

namespace gerosim::solver::steady {

/// At a cycle's end: the largest change of a state over the cycle, in tolerances, and the decay
/// per cycle of the slowest error that may be left. The cycle is periodic when
/// mismatch < 1 - decay: an error decaying by that ratio per cycle then has less than the
/// tolerance left.
struct Verdict {
  double mismatch = 0;
  double decay = 0;
};

class Memory {
public:
  virtual ~Memory() = default;
  /// Integrates from the run's start (t_start < 0) to the cycle's (t = 0), jumping over the
  /// approach where it can; false if this memory needs only a plain advance.
  virtual bool pre_roll(CvodeIntegrator& integrator, std::vector<double>& y, double t_start) {
    (void)integrator, (void)y, (void)t_start;
    return false;
  }
  /// Adds this memory's mismatch and decay to `verdict` at the end of a cycle that began at
  /// `cycle_start`; `mean_delivery_Pa` and `mean_mass_out_kg_s` are the cycle's means.
  virtual void judge(const std::vector<double>& cycle_start, const std::vector<double>& end, double mean_delivery_Pa,
                     double mean_mass_out_kg_s, Verdict& verdict) {
    (void)cycle_start, (void)end, (void)mean_delivery_Pa, (void)mean_mass_out_kg_s, (void)verdict;
  }
};

}  // namespace gerosim::solver::steady
