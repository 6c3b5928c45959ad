#include <cvodes/cvodes.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numeric>

#include "gerosim/core/error.hpp"
#include "gerosim/solver/ode.hpp"
#include "sundials_kernels.hpp"

namespace gerosim::solver {

struct CvodeIntegrator::Impl {
  OdeSystem& system;
  SUNContext context = nullptr;
  N_Vector y = nullptr, abstol = nullptr, quad = nullptr, quad_abstol = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  void* cvode = nullptr;
  double t = 0;
  std::vector<double> state, quadratures;
  sunindextype active = 0;            // states with Jacobian columns (all but a passive tail)
  N_Vector weights = nullptr;         // CVODE's error weights, for the difference quotients
  long jacobian_rhs_evaluations = 0;  // ours, with a passive tail (CVODE counts its own)

  explicit Impl(OdeSystem& s) : system(s) {}
  ~Impl() {
    if (cvode) CVodeFree(&cvode);
    if (linear_solver) SUNLinSolFree(linear_solver);
    if (matrix) SUNMatDestroy(matrix);
    if (abstol) N_VDestroy(abstol);
    if (quad) N_VDestroy(quad);
    if (quad_abstol) N_VDestroy(quad_abstol);
    if (weights) N_VDestroy(weights);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }

  // C callback: never lets an exception through.
  static int rhs(realtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    try {
      return self->system.rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    } catch (...) {
      return -1;
    }
  }

  static int quadrature_rhs(realtype t, N_Vector y, N_Vector qdot, void* user) {
    auto* self = static_cast<Impl*>(user);
    try {
      return self->system.quadrature_rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(qdot));
    } catch (...) {
      return -1;
    }
  }

  // CVODE's dense difference-quotient Jacobian (cvLsDenseDQJac: the same increments, min_inc
  // from the full size), for the active columns only; the passive ones stay zero.
  static int passive_tail_jacobian(realtype t, N_Vector y, N_Vector fy, SUNMatrix jacobian, void* user, N_Vector,
                                   N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(user);
    try {
      const sunindextype n = SUNDenseMatrix_Columns(jacobian);
      if (CVodeGetErrWeights(self->cvode, self->weights) != CV_SUCCESS) return -1;
      realtype h = 0;
      CVodeGetCurrentStep(self->cvode, &h);
      double* yd = N_VGetArrayPointer(y);
      const double* f = N_VGetArrayPointer(fy);
      const double* w = N_VGetArrayPointer(self->weights);
      const double srur = std::sqrt(DBL_EPSILON), fnorm = N_VWrmsNorm(fy, self->weights);
      const double min_inc = fnorm != 0 ? 1000 * std::abs(h) * DBL_EPSILON * static_cast<double>(n) * fnorm : 1.0;
      SUNMatZero(jacobian);
      for (sunindextype j = 0; j < self->active; ++j) {
        double* column = SUNDenseMatrix_Column(jacobian, j);
        const double saved = yd[j], inc = std::max(srur * std::abs(saved), min_inc / w[j]);
        yd[j] += inc;
        const int flag = self->system.rhs(t, yd, column);
        ++self->jacobian_rhs_evaluations;
        yd[j] = saved;
        if (flag != 0) return flag;
        const double inverse = 1 / inc;
        for (sunindextype i = 0; i < n; ++i) column[i] = inverse * column[i] - inverse * f[i];
      }
      return 0;
    } catch (...) {
      return -1;
    }
  }

  void check(int flag, const char* call) const {
    if (flag < 0)
      throw NumericalError(fmt::format("CVODE {} failed with {} ({})", call, CVodeGetReturnFlagName(flag), flag));
  }
};

CvodeIntegrator::CvodeIntegrator(OdeSystem& system, double t0, const std::vector<double>& y0,
                                 const IntegratorOptions& options)
    : impl_(std::make_unique<Impl>(system)) {
  Impl& m = *impl_;
  const auto n = static_cast<sunindextype>(system.size());
  if (y0.size() != system.size()) throw NumericalError("CvodeIntegrator: initial state has the wrong size");
  if (SUNContext_Create(nullptr, &m.context) != 0) throw NumericalError("SUNContext_Create failed");
  m.y = N_VNew_Serial(n, m.context);
  m.abstol = N_VNew_Serial(n, m.context);
  if (!m.y || !m.abstol) throw NumericalError("SUNDIALS could not allocate vectors");
  sundials_kernels::install(m.y);  // CVODE's own vectors are clones of y and inherit the kernels
  sundials_kernels::install(m.abstol);
  std::copy(y0.begin(), y0.end(), N_VGetArrayPointer(m.y));
  for (sunindextype i = 0; i < n; ++i)
    NV_Ith_S(m.abstol, i) = options.absolute_tolerance.empty() ? 1e-3 : options.absolute_tolerance.at(i);
  m.cvode = CVodeCreate(CV_BDF, m.context);
  if (!m.cvode) throw NumericalError("CVodeCreate failed");
  m.check(CVodeInit(m.cvode, &Impl::rhs, t0, m.y), "CVodeInit");
  m.check(CVodeSetUserData(m.cvode, &m), "CVodeSetUserData");
  // CVODE's own messages would go to stderr; failures are reported through NumericalError.
  m.check(CVodeSetErrHandlerFn(m.cvode, [](int, const char*, const char*, char*, void*) {}, nullptr),
          "CVodeSetErrHandlerFn");
  m.check(CVodeSVtolerances(m.cvode, options.relative_tolerance, m.abstol), "CVodeSVtolerances");
  const sunindextype band = std::min<sunindextype>(options.band_half_width, n - 1);
  m.active = n;
  if (band > 0) {
    m.matrix = sundials_kernels::band_matrix(n, band, m.context);
    m.linear_solver = sundials_kernels::band_solver(m.context);
  } else {
    m.matrix = sundials_kernels::dense_matrix(n, m.context);
    const auto passive = static_cast<sunindextype>(std::min(system.passive_tail(), system.size() - 1));
    m.active = n - passive;
    m.linear_solver = sundials_kernels::dense_solver(n, m.active, m.context);
    if (passive > 0) m.weights = N_VClone(m.y);
  }
  if (!m.matrix || !m.linear_solver || (m.active < n && !m.weights))
    throw NumericalError("SUNDIALS could not allocate the linear solver");
  m.check(CVodeSetLinearSolver(m.cvode, m.linear_solver, m.matrix), "CVodeSetLinearSolver");
  if (m.active < n) m.check(CVodeSetJacFn(m.cvode, &Impl::passive_tail_jacobian), "CVodeSetJacFn");
  m.check(CVodeSetMaxNumSteps(m.cvode, options.max_steps), "CVodeSetMaxNumSteps");
  if (options.max_step > 0) m.check(CVodeSetMaxStep(m.cvode, options.max_step), "CVodeSetMaxStep");
  m.check(CVodeSetMaxErrTestFails(m.cvode, 20), "CVodeSetMaxErrTestFails");
  m.check(CVodeSetMaxConvFails(m.cvode, 50), "CVodeSetMaxConvFails");
  if (const auto nq = static_cast<sunindextype>(system.quadrature_size()); nq > 0) {
    m.quad = N_VNew_Serial(nq, m.context);
    m.quad_abstol = N_VNew_Serial(nq, m.context);
    if (!m.quad || !m.quad_abstol) throw NumericalError("SUNDIALS could not allocate the quadrature vectors");
    sundials_kernels::install(m.quad);
    sundials_kernels::install(m.quad_abstol);
    for (sunindextype i = 0; i < nq; ++i) {
      NV_Ith_S(m.quad, i) = 0;
      NV_Ith_S(m.quad_abstol, i) =
          options.quadrature_absolute_tolerance.empty() ? 1e-3 : options.quadrature_absolute_tolerance.at(i);
    }
    m.check(CVodeQuadInit(m.cvode, &Impl::quadrature_rhs, m.quad), "CVodeQuadInit");
    m.check(CVodeQuadSVtolerances(m.cvode, options.relative_tolerance, m.quad_abstol), "CVodeQuadSVtolerances");
    m.check(CVodeSetQuadErrCon(m.cvode, SUNTRUE), "CVodeSetQuadErrCon");
    m.quadratures.assign(static_cast<std::size_t>(nq), 0.0);
  }
  m.t = t0;
  m.state = y0;
}

CvodeIntegrator::~CvodeIntegrator() = default;

const std::vector<double>& CvodeIntegrator::advance(double t_out) {
  Impl& m = *impl_;
  realtype t_reached = m.t;
  const int flag = CVode(m.cvode, t_out, m.y, &t_reached, CV_NORMAL);
  const double* y = N_VGetArrayPointer(m.y);
  std::copy(y, y + m.state.size(), m.state.begin());
  m.t = t_reached;
  if (m.quad && flag >= 0) {
    realtype t_quad = 0;
    m.check(CVodeGetQuad(m.cvode, &t_quad, m.quad), "CVodeGetQuad");
    const double* q = N_VGetArrayPointer(m.quad);
    std::copy(q, q + m.quadratures.size(), m.quadratures.begin());
  }
  if (flag < 0) {
    // Name the components with the largest weighted local error estimates.
    std::string worst;
    N_Vector weights = N_VClone(m.y), errors = N_VClone(m.y);
    if (weights && errors && CVodeGetErrWeights(m.cvode, weights) == CV_SUCCESS &&
        CVodeGetEstLocalErrors(m.cvode, errors) == CV_SUCCESS) {
      std::vector<std::size_t> order(m.state.size());
      std::iota(order.begin(), order.end(), 0);
      auto score = [&](std::size_t i) { return std::abs(NV_Ith_S(errors, i) * NV_Ith_S(weights, i)); };
      std::sort(order.begin(), order.end(), [&](auto a, auto b) { return score(a) > score(b); });
      for (std::size_t k = 0; k < std::min<std::size_t>(3, order.size()); ++k)
        worst += fmt::format("{}{} (weighted error {:.3g}, value {:.6g})", k ? ", " : "",
                             m.system.component_name(order[k]), score(order[k]), m.state[order[k]]);
    }
    if (weights) N_VDestroy(weights);
    if (errors) N_VDestroy(errors);
    throw NumericalError(fmt::format("integrator failed with CVODE flag {} ({}) at {}; worst components: {}",
                                     CVodeGetReturnFlagName(flag), flag, m.system.describe(m.t, m.state),
                                     worst.empty() ? "unknown" : worst));
  }
  return m.state;
}

void CvodeIntegrator::reinitialize(double t, const std::vector<double>& y) {
  Impl& m = *impl_;
  std::copy(y.begin(), y.end(), N_VGetArrayPointer(m.y));
  m.check(CVodeReInit(m.cvode, t, m.y), "CVodeReInit");
  if (m.quad) {
    std::copy(m.quadratures.begin(), m.quadratures.end(), N_VGetArrayPointer(m.quad));
    m.check(CVodeQuadReInit(m.cvode, m.quad), "CVodeQuadReInit");
  }
  m.t = t;
  m.state = y;
}

const std::vector<double>& CvodeIntegrator::quadratures() const { return impl_->quadratures; }

double CvodeIntegrator::time() const { return impl_->t; }

IntegratorStatistics CvodeIntegrator::statistics() const {
  IntegratorStatistics s;
  void* c = impl_->cvode;
  CVodeGetNumSteps(c, &s.steps);
  CVodeGetNumRhsEvals(c, &s.rhs_evaluations);
  long lin_rhs = 0;
  CVodeGetNumLinRhsEvals(c, &lin_rhs);
  s.rhs_evaluations += lin_rhs + impl_->jacobian_rhs_evaluations;  // the difference-quotient Jacobian's evaluations count too
  CVodeGetNumJacEvals(c, &s.jacobian_evaluations);
  CVodeGetNumLinSolvSetups(c, &s.linear_setups);
  CVodeGetNumErrTestFails(c, &s.error_test_failures);
  CVodeGetNumNonlinSolvConvFails(c, &s.nonlinear_failures);
  return s;
}

}  // namespace gerosim::solver
