#pragma once
// An ODE system y' = f(t, y) and the one CVODE wrapper of gerosim (in the shape of Cantera's
// CVodesIntegrator): it owns all SUNDIALS memory, applies options at initialisation, checks
// every return code and turns failures into NumericalError naming the CVODE flag, the time and
// the worst error components. No SUNDIALS type appears in this header.
#include <memory>
#include <string>
#include <vector>

namespace gerosim::solver {

class OdeSystem {
public:
  virtual ~OdeSystem() = default;
  virtual std::size_t size() const = 0;
  /// ydot = f(t, y). Return 0 on success, > 0 for a recoverable problem (the integrator retries
  /// with a smaller step), < 0 for an unrecoverable one. Must not throw.
  virtual int rhs(double t, const double* y, double* ydot) = 0;
  /// Describes the state for error messages (e.g. "t = ... s, shaft angle ... deg").
  virtual std::string describe(double t, const std::vector<double>& y) const = 0;
  /// Name of state component i, for error messages.
  virtual std::string component_name(std::size_t i) const = 0;
  /// Quadratures: integrals q' = g(t, y) that feed nothing back, integrated with error control
  /// but outside the Newton iteration (CVODES quadratures). None by default.
  virtual std::size_t quadrature_size() const { return 0; }
  virtual int quadrature_rhs(double /*t*/, const double* /*y*/, double* /*qdot*/) { return 0; }
  /// How many trailing states no right-hand side reads (running integrals kept as states so
  /// that the Newton iteration controls them): their Jacobian columns are zero, so the dense
  /// Newton systems are factorised on the other states only and the tail follows by
  /// substitution. None by default.
  virtual std::size_t passive_tail() const { return 0; }
};

struct IntegratorOptions {
  double relative_tolerance = 1e-7;
  std::vector<double> absolute_tolerance;  ///< per component; empty: 1e-3 for every component
  double max_step = 0;                     ///< 0: no limit
  long max_steps = 500000;                 ///< between two outputs
  /// > 0: banded Newton matrix with this upper and lower half-bandwidth (CVODE's banded
  /// difference quotients cost 2 w + 1 right-hand sides per Jacobian instead of one per state).
  /// Couplings outside the band are left out of the Newton matrix only, never of the model.
  long band_half_width = 0;
  std::vector<double> quadrature_absolute_tolerance;  ///< per quadrature (the relative one is shared)
};

struct IntegratorStatistics {
  long steps = 0, rhs_evaluations = 0, jacobian_evaluations = 0, linear_setups = 0, error_test_failures = 0,
       nonlinear_failures = 0;
};

/// BDF, Newton iteration, dense (or banded) direct linear solver with CVODE's difference-quotient
/// Jacobian (with a passive tail: the same quotients for the other states only, and the block
/// lower-triangular solve).
class CvodeIntegrator {
public:
  CvodeIntegrator(OdeSystem& system, double t0, const std::vector<double>& y0, const IntegratorOptions& options);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  /// Integrates to t_out (CV_NORMAL) and returns the state there. Throws NumericalError.
  const std::vector<double>& advance(double t_out);
  /// Restarts at (t, y) with the same options (after a jump of the state); quadratures go on
  /// from their current values.
  void reinitialize(double t, const std::vector<double>& y);
  /// The quadratures at the time of the last advance() (empty if the system has none).
  const std::vector<double>& quadratures() const;
  double time() const;
  IntegratorStatistics statistics() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gerosim::solver
