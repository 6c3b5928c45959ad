#pragma once
// The report of a run (Result) from its periodic cycle: samples with loads and the bearing's
// position, means and extremes, friction and efficiencies, the spectrum, and the checks that
// refuse a physically impossible result.
#include "gerosim/solver/ode.hpp"
#include "run_context.hpp"
#include "steady_periodic.hpp"

namespace gerosim::solver::steady {

/// The result of the periodic `cycle` of a run that started at t_start; throws NumericalError
/// for a non-finite or unphysical result.
Result report_of(const RunContext& run, const PeriodicCycle& cycle, double t_start, const IntegratorStatistics& stats);

}  // namespace gerosim::solver::steady
