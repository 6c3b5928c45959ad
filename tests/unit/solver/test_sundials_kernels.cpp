// The project's vector, matrix and direct-solver kernels for CVODE against SUNDIALS's own
// (nvector_serial, sunmatrix_band, sunlinsol_dense, sunlinsol_band), which they replace only
// because Debian builds those without optimisation: the same results on random data, and the
// direct solvers' solutions checked by their residuals on the original matrices.
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <random>
#include <vector>

#include "../../../solver/src/sundials_kernels.hpp"

namespace {

namespace kernels = gerosim::solver::sundials_kernels;

struct Context {
  SUNContext context = nullptr;
  Context() { SUNContext_Create(nullptr, &context); }
  ~Context() { SUNContext_Free(&context); }
};

// Two vectors of equal content: one with SUNDIALS's serial kernels, one with ours.
struct VectorPair {
  N_Vector reference, ours;
  VectorPair(sunindextype n, SUNContext c, std::mt19937& rng, double low = -3, double high = 3)
      : reference(N_VNew_Serial(n, c)), ours(N_VNew_Serial(n, c)) {
    kernels::install(ours);
    std::uniform_real_distribution<double> u(low, high);
    for (sunindextype i = 0; i < n; ++i) NV_Ith_S(reference, i) = NV_Ith_S(ours, i) = u(rng);
  }
  ~VectorPair() {
    N_VDestroy(reference);
    N_VDestroy(ours);
  }
  void expect_equal(const char* what) const {
    for (sunindextype i = 0; i < NV_LENGTH_S(ours); ++i)
      ASSERT_NEAR(NV_Ith_S(ours, i), NV_Ith_S(reference, i), 1e-14 * (1 + std::abs(NV_Ith_S(reference, i))))
          << what << ", element " << i;
  }
};

void expect_close(double ours, double reference, const char* what) {
  EXPECT_NEAR(ours, reference, 1e-13 * (1 + std::abs(reference))) << what;
}

TEST(SundialsKernels, EveryVectorOperationAgreesWithTheSerialVector) {
  Context c;
  std::mt19937 rng(7);
  for (sunindextype n : {1, 5, 37, 110}) {
    VectorPair x(n, c.context, rng), y(n, c.context, rng), z(n, c.context, rng), w(n, c.context, rng, 0.1, 2);
    VectorPair mask(n, c.context, rng, -1, 1), constraints(n, c.context, rng, -2.49, 2.49);
    for (sunindextype i = 0; i < n; ++i) {  // constraint codes -2, -1, 0, 1, 2; zeros in x and y
      NV_Ith_S(constraints.reference, i) = NV_Ith_S(constraints.ours, i) = std::round(NV_Ith_S(constraints.ours, i));
      if (i % 4 == 1) NV_Ith_S(y.reference, i) = NV_Ith_S(y.ours, i) = 0;
      if (i % 5 == 2) {  // on the boundary of a strict and of a loose constraint
        NV_Ith_S(x.reference, i) = NV_Ith_S(x.ours, i) = 0;
        NV_Ith_S(constraints.reference, i) = NV_Ith_S(constraints.ours, i) = i % 2 ? 2 : -1;
      }
    }
    // Results computed by N_V* go through the ops tables; the references call nvector_serial's
    // functions directly, whatever the table says.
    N_VLinearSum(0.7, x.ours, -1.3, y.ours, z.ours);
    N_VLinearSum_Serial(0.7, x.reference, -1.3, y.reference, z.reference);
    z.expect_equal("linear sum");
    N_VLinearSum(2.0, z.ours, 1.0, x.ours, z.ours);  // in place
    N_VLinearSum_Serial(2.0, z.reference, 1.0, x.reference, z.reference);
    z.expect_equal("linear sum in place");
    N_VProd(x.ours, w.ours, z.ours);
    N_VProd_Serial(x.reference, w.reference, z.reference);
    z.expect_equal("product");
    N_VDiv(x.ours, w.ours, z.ours);
    N_VDiv_Serial(x.reference, w.reference, z.reference);
    z.expect_equal("quotient");
    N_VScale(-2.5, x.ours, z.ours);
    N_VScale_Serial(-2.5, x.reference, z.reference);
    z.expect_equal("scale");
    N_VAbs(x.ours, z.ours);
    N_VAbs_Serial(x.reference, z.reference);
    z.expect_equal("abs");
    N_VInv(w.ours, z.ours);
    N_VInv_Serial(w.reference, z.reference);
    z.expect_equal("inverse");
    N_VAddConst(x.ours, 0.25, z.ours);
    N_VAddConst_Serial(x.reference, 0.25, z.reference);
    z.expect_equal("add constant");
    N_VCompare(1.0, x.ours, z.ours);
    N_VCompare_Serial(1.0, x.reference, z.reference);
    z.expect_equal("compare");
    EXPECT_EQ(N_VInvTest(y.ours, z.ours), N_VInvTest_Serial(y.reference, z.reference));
    z.expect_equal("inverse test");
    EXPECT_EQ(N_VConstrMask(constraints.ours, x.ours, z.ours),
              N_VConstrMask_Serial(constraints.reference, x.reference, z.reference));
    z.expect_equal("constraint mask");
    expect_close(N_VDotProd(x.ours, y.ours), N_VDotProd_Serial(x.reference, y.reference), "dot product");
    expect_close(N_VMaxNorm(x.ours), N_VMaxNorm_Serial(x.reference), "max norm");
    expect_close(N_VWrmsNorm(x.ours, w.ours), N_VWrmsNorm_Serial(x.reference, w.reference), "wrms norm");
    expect_close(N_VWrmsNormMask(x.ours, w.ours, mask.ours), N_VWrmsNormMask_Serial(x.reference, w.reference, mask.reference),
                 "masked wrms norm");
    expect_close(N_VMin(x.ours), N_VMin_Serial(x.reference), "min");
    expect_close(N_VWL2Norm(x.ours, w.ours), N_VWL2Norm_Serial(x.reference, w.reference), "weighted l2 norm");
    expect_close(N_VL1Norm(x.ours), N_VL1Norm_Serial(x.reference), "l1 norm");
    expect_close(N_VMinQuotient(x.ours, y.ours), N_VMinQuotient_Serial(x.reference, y.reference), "min quotient");
    expect_close(N_VWSqrSumLocal(x.ours, w.ours), N_VWSqrSumLocal_Serial(x.reference, w.reference), "square sum");

    // Fused operations, with the result one of the inputs as CVODE uses them.
    double coefficients[] = {1.5, -0.5, 2.0};
    N_Vector ours_in[] = {z.ours, x.ours, y.ours}, reference_in[] = {z.reference, x.reference, y.reference};
    N_VLinearCombination(3, coefficients, ours_in, z.ours);
    N_VLinearCombination_Serial(3, coefficients, reference_in, z.reference);
    z.expect_equal("linear combination");
    N_Vector ours_y[] = {y.ours, z.ours}, reference_y[] = {y.reference, z.reference};
    N_VScaleAddMulti(2, coefficients, x.ours, ours_y, ours_y);
    N_VScaleAddMulti_Serial(2, coefficients, x.reference, reference_y, reference_y);
    y.expect_equal("scale-add multi, first");
    z.expect_equal("scale-add multi, second");
    double ours_dots[2], reference_dots[2];
    N_VDotProdMulti(2, x.ours, ours_y, ours_dots);
    N_VDotProdMulti_Serial(2, x.reference, reference_y, reference_dots);
    expect_close(ours_dots[1], reference_dots[1], "dot product multi");

    N_Vector clone = N_VClone(x.ours);  // CVODE's vectors are clones
    EXPECT_EQ(clone->ops->nvwrmsnorm, x.ours->ops->nvwrmsnorm);
    EXPECT_NE(clone->ops->nvwrmsnorm, x.reference->ops->nvwrmsnorm);
    N_VDestroy(clone);
  }
}

// A random band matrix, with small diagonal entries (so that the LU must interchange rows) or
// with a dominant diagonal (no interchanges: the factor keeps the matrix's upper bandwidth).
void fill_band(SUNMatrix a, sunindextype n, sunindextype width, bool dominant, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  for (sunindextype j = 0; j < n; ++j)
    for (sunindextype i = std::max<sunindextype>(0, j - width); i <= std::min(n - 1, j + width); ++i)
      SM_ELEMENT_B(a, i, j) = i == j ? (dominant ? 30 + u(rng) : 0.01 * u(rng)) : u(rng);
}

TEST(SundialsKernels, TheBandSolverSolvesWhatSundialsBandSolverSolves) {
  Context c;
  std::mt19937 rng(11);
  for (sunindextype n : {1, 2, 7, 60, 110}) {
    for (auto [width, dominant] : {std::pair<sunindextype, bool>{1, false}, {5, false}, {1, true}, {5, true}}) {
      const sunindextype w = std::min(width, n - 1);
      SUNMatrix ours = kernels::band_matrix(n, w, c.context), reference = SUNBandMatrix(n, w, w, c.context);
      SUNMatrix original = SUNMatClone(ours);
      ASSERT_EQ(original->ops->scaleaddi, ours->ops->scaleaddi);  // a clone keeps the kernels
      fill_band(original, n, w, dominant, rng);
      // M = I + c J, formed as CVODE forms it: a copy of the saved J, then scale and add I.
      ASSERT_EQ(SUNMatCopy(original, ours), SUNMAT_SUCCESS);
      ASSERT_EQ(SUNMatCopy_Band(original, reference), SUNMAT_SUCCESS);
      // gamma large enough that I - gamma J keeps J's small diagonal, or J's dominant diagonal.
      const double scale_J = dominant ? 0.3 : -30;
      ASSERT_EQ(SUNMatScaleAddI(scale_J, ours), SUNMAT_SUCCESS);
      ASSERT_EQ(SUNMatScaleAddI_Band(scale_J, reference), SUNMAT_SUCCESS);
      for (sunindextype j = 0; j < n; ++j)
        for (sunindextype i = std::max<sunindextype>(0, j - w); i <= std::min(n - 1, j + w); ++i)
          ASSERT_DOUBLE_EQ(SM_ELEMENT_B(ours, i, j), SM_ELEMENT_B(reference, i, j));
      SUNMatrix m = SUNMatClone(ours);
      SUNMatCopy(ours, m);  // the matrix before the factorisation, for the residual

      N_Vector b = N_VNew_Serial(n, c.context), x = N_VNew_Serial(n, c.context), x_reference = N_VNew_Serial(n, c.context);
      std::uniform_real_distribution<double> u(-1, 1);
      for (sunindextype i = 0; i < n; ++i) NV_Ith_S(b, i) = u(rng);
      SUNLinearSolver solver = kernels::band_solver(c.context), reference_solver = SUNLinSol_Band(b, reference, c.context);
      ASSERT_EQ(SUNLinSolSetup(solver, ours), SUNLS_SUCCESS);
      ASSERT_EQ(SUNLinSolSetup(reference_solver, reference), SUNLS_SUCCESS);
      ASSERT_EQ(SUNLinSolSolve(solver, ours, x, b, 0), SUNLS_SUCCESS);
      ASSERT_EQ(SUNLinSolSolve(reference_solver, reference, x_reference, b, 0), SUNLS_SUCCESS);
      double scale = 0;
      for (sunindextype i = 0; i < n; ++i) scale = std::max(scale, std::abs(NV_Ith_S(x_reference, i)));
      for (sunindextype i = 0; i < n; ++i) {
        EXPECT_NEAR(NV_Ith_S(x, i), NV_Ith_S(x_reference, i), 1e-10 * scale) << "n " << n << ", width " << w << (dominant ? ", dominant" : "") << ", row " << i;
        double residual = -NV_Ith_S(b, i);
        for (sunindextype j = std::max<sunindextype>(0, i - w); j <= std::min(n - 1, i + w); ++j)
          residual += SM_ELEMENT_B(m, i, j) * NV_Ith_S(x, j);
        EXPECT_NEAR(residual, 0, 1e-11 * scale) << "n " << n << ", width " << w << ", row " << i;
      }
      // In place (x the right-hand side), as CVODE may call it.
      N_VScale(1.0, b, x_reference);
      ASSERT_EQ(SUNLinSolSolve(solver, ours, x_reference, x_reference, 0), SUNLS_SUCCESS);
      for (sunindextype i = 0; i < n; ++i) EXPECT_DOUBLE_EQ(NV_Ith_S(x_reference, i), NV_Ith_S(x, i));

      for (auto v : {b, x, x_reference}) N_VDestroy(v);
      for (auto s : {solver, reference_solver}) SUNLinSolFree(s);
      for (auto a : {ours, reference, original, m}) SUNMatDestroy(a);
    }
  }
}

TEST(SundialsKernels, TheDenseSolverSolvesABlockLowerTriangularSystem) {
  Context c;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto [n, active] : {std::pair<sunindextype, sunindextype>{15, 10}, {15, 15}, {6, 1}, {1, 1}}) {
    SUNMatrix a = kernels::dense_matrix(n, c.context), original = SUNDenseMatrix(n, n, c.context);
    for (sunindextype j = 0; j < n; ++j)
      for (sunindextype i = 0; i < n; ++i)  // [[A, 0], [C, I]], A with small diagonal entries
        SM_ELEMENT_D(original, i, j) = j >= active ? (i == j ? 1.0 : 0.0) : (i == j ? 0.01 : 1.0) * u(rng);
    SUNMatCopy(original, a);
    N_Vector b = N_VNew_Serial(n, c.context), x = N_VNew_Serial(n, c.context);
    for (sunindextype i = 0; i < n; ++i) NV_Ith_S(b, i) = u(rng);
    SUNLinearSolver solver = kernels::dense_solver(n, active, c.context);
    ASSERT_EQ(SUNLinSolSetup(solver, a), SUNLS_SUCCESS);
    ASSERT_EQ(SUNLinSolSolve(solver, a, x, b, 0), SUNLS_SUCCESS);
    for (sunindextype i = 0; i < n; ++i) {
      double residual = -NV_Ith_S(b, i);
      for (sunindextype j = 0; j < n; ++j) residual += SM_ELEMENT_D(original, i, j) * NV_Ith_S(x, j);
      EXPECT_NEAR(residual, 0, 1e-11) << "n " << n << ", active " << active << ", row " << i;
    }
    // A zero column makes the factorisation fail recoverably (CVODE then retries).
    for (sunindextype i = 0; i < n; ++i) SM_ELEMENT_D(a, i, 0) = 0;
    EXPECT_EQ(SUNLinSolSetup(solver, a), SUNLS_LUFACT_FAIL);
    N_VDestroy(b);
    N_VDestroy(x);
    SUNLinSolFree(solver);
    SUNMatDestroy(a);
    SUNMatDestroy(original);
  }
}

}  // namespace
