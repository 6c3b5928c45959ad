#include "sundials_kernels.hpp"

#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace gerosim::solver::sundials_kernels {

namespace {

// ---- serial vectors: the definitions of nvector_serial.c, element by element ----

sunindextype length(N_Vector v) { return NV_LENGTH_S(v); }
double* data(N_Vector v) { return NV_DATA_S(v); }

void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
void constant(double c, N_Vector z) { std::fill_n(data(z), length(z), c); }
void product(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = xd[i] * yd[i];
}
void divide(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = xd[i] / yd[i];
}
void scale(double c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = c * xd[i];
}
void absolute(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = std::abs(xd[i]);
}
void inverse(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = 1.0 / xd[i];
}
void add_constant(N_Vector x, double b, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = xd[i] + b;
}
double dot(N_Vector x, N_Vector y) {
  const double *xd = data(x), *yd = data(y);
  double sum = 0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}
double max_norm(N_Vector x) {
  const double* xd = data(x);
  double m = 0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) m = std::max(m, std::abs(xd[i]));
  return m;
}
double weighted_square_sum(N_Vector x, N_Vector w) {
  const double *xd = data(x), *wd = data(w);
  double sum = 0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) {
    const double p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}
double weighted_square_sum_masked(N_Vector x, N_Vector w, N_Vector id) {
  const double *xd = data(x), *wd = data(w), *idd = data(id);
  double sum = 0;
  for (sunindextype i = 0, n = length(x); i < n; ++i)
    if (idd[i] > 0) {
      const double p = xd[i] * wd[i];
      sum += p * p;
    }
  return sum;
}
double wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(weighted_square_sum(x, w) / static_cast<double>(length(x)));
}
double wrms_norm_masked(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(weighted_square_sum_masked(x, w, id) / static_cast<double>(length(x)));
}
double minimum(N_Vector x) {
  const double* xd = data(x);
  double m = xd[0];
  for (sunindextype i = 1, n = length(x); i < n; ++i) m = std::min(m, xd[i]);
  return m;
}
double weighted_l2_norm(N_Vector x, N_Vector w) { return std::sqrt(weighted_square_sum(x, w)); }
double l1_norm(N_Vector x) {
  const double* xd = data(x);
  double sum = 0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) sum += std::abs(xd[i]);
  return sum;
}
void compare(double c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = std::abs(xd[i]) >= c ? 1.0 : 0.0;
}
booleantype inverse_test(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  booleantype ok = SUNTRUE;
  for (sunindextype i = 0, n = length(x); i < n; ++i) {
    if (xd[i] == 0) {
      ok = SUNFALSE;
    } else {
      zd[i] = 1.0 / xd[i];
    }
  }
  return ok;
}
// m_i = 1 where x_i violates the constraint c_i (2: > 0, 1: >= 0, -1: <= 0, -2: < 0).
booleantype constraint_mask(N_Vector c, N_Vector x, N_Vector m) {
  const double *cd = data(c), *xd = data(x);
  double* md = data(m);
  bool ok = true;
  for (sunindextype i = 0, n = length(x); i < n; ++i) {
    md[i] = 0;
    if (cd[i] == 0) continue;
    const bool strict = std::abs(cd[i]) > 1.5, positive = cd[i] > 0;
    const double v = positive ? xd[i] : -xd[i];
    if ((strict && v <= 0) || (!strict && v < 0)) {
      ok = false;
      md[i] = 1;
    }
  }
  return ok ? SUNTRUE : SUNFALSE;
}
double min_quotient(N_Vector num, N_Vector denom) {
  const double *nd = data(num), *dd = data(denom);
  double m = BIG_REAL;
  for (sunindextype i = 0, n = length(num); i < n; ++i)
    if (dd[i] != 0) m = std::min(m, nd[i] / dd[i]);
  return m;
}

// Fused operations, element by element, so that z may be one of the inputs.
int linear_combination(int count, double* c, N_Vector* x, N_Vector z) {
  double* zd = data(z);
  const sunindextype n = length(z);
  for (sunindextype i = 0; i < n; ++i) {
    double sum = c[0] * data(x[0])[i];
    for (int k = 1; k < count; ++k) sum += c[k] * data(x[k])[i];
    zd[i] = sum;
  }
  return 0;
}
int scale_add_multi(int count, double* a, N_Vector x, N_Vector* y, N_Vector* z) {
  const double* xd = data(x);
  const sunindextype n = length(x);
  for (int k = 0; k < count; ++k) {
    const double* yd = data(y[k]);
    double* zd = data(z[k]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = a[k] * xd[i] + yd[i];
  }
  return 0;
}
int dot_multi(int count, N_Vector x, N_Vector* y, double* d) {
  for (int k = 0; k < count; ++k) d[k] = dot(x, y[k]);
  return 0;
}

// ---- matrices: SUNDIALS's storage, whole columns at a time ----

int dense_zero(SUNMatrix a) {
  std::memset(SM_DATA_D(a), 0, sizeof(double) * static_cast<std::size_t>(SM_LDATA_D(a)));
  return SUNMAT_SUCCESS;
}
int dense_copy(SUNMatrix from, SUNMatrix to) {
  if (SM_LDATA_D(from) != SM_LDATA_D(to) || SM_ROWS_D(from) != SM_ROWS_D(to)) return SUNMAT_ILL_INPUT;
  std::memcpy(SM_DATA_D(to), SM_DATA_D(from), sizeof(double) * static_cast<std::size_t>(SM_LDATA_D(from)));
  return SUNMAT_SUCCESS;
}
int dense_scale_add_identity(double c, SUNMatrix a) {  // A = c A + I
  double* d = SM_DATA_D(a);
  const sunindextype rows = SM_ROWS_D(a), columns = SM_COLUMNS_D(a);
  for (sunindextype i = 0, n = SM_LDATA_D(a); i < n; ++i) d[i] *= c;
  for (sunindextype j = 0; j < std::min(rows, columns); ++j) d[j * rows + j] += 1.0;
  return SUNMAT_SUCCESS;
}

SUNMatrix with_dense_kernels(SUNMatrix m);
SUNMatrix dense_clone(SUNMatrix a) {
  return with_dense_kernels(SUNDenseMatrix(SM_ROWS_D(a), SM_COLUMNS_D(a), a->sunctx));
}
SUNMatrix with_dense_kernels(SUNMatrix m) {
  if (!m) return nullptr;
  m->ops->zero = dense_zero;
  m->ops->copy = dense_copy;
  m->ops->scaleaddi = dense_scale_add_identity;
  m->ops->clone = dense_clone;
  return m;
}

int band_zero(SUNMatrix a) {
  std::memset(SM_DATA_B(a), 0, sizeof(double) * static_cast<std::size_t>(SM_LDATA_B(a)));
  return SUNMAT_SUCCESS;
}
bool same_band_shape(SUNMatrix a, SUNMatrix b) {
  return SM_COLUMNS_B(a) == SM_COLUMNS_B(b) && SM_UBAND_B(a) == SM_UBAND_B(b) && SM_LBAND_B(a) == SM_LBAND_B(b) &&
         SM_SUBAND_B(a) == SM_SUBAND_B(b);
}
int band_copy(SUNMatrix from, SUNMatrix to) {
  if (!same_band_shape(from, to)) return SUNMatCopy_Band(from, to);  // SUNDIALS widens the target
  std::memcpy(SM_DATA_B(to), SM_DATA_B(from), sizeof(double) * static_cast<std::size_t>(SM_LDATA_B(from)));
  return SUNMAT_SUCCESS;
}
int band_scale_add_identity(double c, SUNMatrix a) {  // A = c A + I; the fill rows stay zero
  double* d = SM_DATA_B(a);
  const sunindextype ldim = SM_LDIM_B(a), diagonal = SM_SUBAND_B(a);
  for (sunindextype i = 0, n = SM_LDATA_B(a); i < n; ++i) d[i] *= c;
  for (sunindextype j = 0, n = SM_COLUMNS_B(a); j < n; ++j) d[j * ldim + diagonal] += 1.0;
  return SUNMAT_SUCCESS;
}
SUNMatrix with_band_kernels(SUNMatrix m);
SUNMatrix band_clone(SUNMatrix a) {
  return with_band_kernels(
      SUNBandMatrixStorage(SM_COLUMNS_B(a), SM_UBAND_B(a), SM_LBAND_B(a), SM_SUBAND_B(a), a->sunctx));
}
SUNMatrix with_band_kernels(SUNMatrix m) {
  if (!m) return nullptr;
  m->ops->zero = band_zero;
  m->ops->copy = band_copy;
  m->ops->scaleaddi = band_scale_add_identity;
  m->ops->clone = band_clone;
  return m;
}

// ---- direct solvers ----

struct DirectSolver {
  sunindextype n = 0, active = 0, last_flag = 0, upper = 0;  // upper: a band factor's upper bandwidth
  std::vector<sunindextype> pivots;
};
DirectSolver& solver_of(SUNLinearSolver s) { return *static_cast<DirectSolver*>(s->content); }

SUNLinearSolver new_direct_solver(sunindextype n, sunindextype active, SUNContext context) {
  SUNLinearSolver s = SUNLinSolNewEmpty(context);
  if (!s) return nullptr;
  s->content = new DirectSolver{n, active, 0, 0, std::vector<sunindextype>(static_cast<std::size_t>(std::max<sunindextype>(n, 1)))};
  s->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
  s->ops->getid = [](SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; };
  s->ops->initialize = [](SUNLinearSolver) { return SUNLS_SUCCESS; };
  s->ops->lastflag = [](SUNLinearSolver self) { return solver_of(self).last_flag; };
  s->ops->free = [](SUNLinearSolver self) {
    if (!self) return SUNLS_SUCCESS;
    delete static_cast<DirectSolver*>(self->content);
    self->content = nullptr;
    SUNLinSolFreeEmpty(self);
    return SUNLS_SUCCESS;
  };
  return s;
}

// LU with row interchanges of the leading a x a block of a column-major matrix with leading
// dimension lda: unit lower L below the diagonal, U on and above. Returns 0, or k + 1 for a zero
// pivot in column k.
sunindextype dense_factor(double* m, sunindextype lda, sunindextype a, sunindextype* pivots) {
  for (sunindextype k = 0; k < a; ++k) {
    double* column_k = m + k * lda;
    sunindextype p = k;
    for (sunindextype i = k + 1; i < a; ++i)
      if (std::abs(column_k[i]) > std::abs(column_k[p])) p = i;
    pivots[k] = p;
    if (column_k[p] == 0) return k + 1;
    if (p != k)
      for (sunindextype j = 0; j < a; ++j) std::swap(m[j * lda + k], m[j * lda + p]);
    const double inverse_pivot = 1.0 / column_k[k];
    for (sunindextype i = k + 1; i < a; ++i) column_k[i] *= inverse_pivot;
    for (sunindextype j = k + 1; j < a; ++j) {
      double* column_j = m + j * lda;
      const double t = column_j[k];
      if (t == 0) continue;
      for (sunindextype i = k + 1; i < a; ++i) column_j[i] -= t * column_k[i];
    }
  }
  return 0;
}

void dense_substitute(const double* m, sunindextype lda, sunindextype a, const sunindextype* pivots, double* b) {
  for (sunindextype k = 0; k < a; ++k)
    if (pivots[k] != k) std::swap(b[k], b[pivots[k]]);
  for (sunindextype k = 0; k < a; ++k) {
    const double* column_k = m + k * lda;
    const double bk = b[k];
    if (bk != 0)
      for (sunindextype i = k + 1; i < a; ++i) b[i] -= column_k[i] * bk;
  }
  for (sunindextype k = a - 1; k >= 0; --k) {
    const double* column_k = m + k * lda;
    b[k] /= column_k[k];
    const double bk = b[k];
    if (bk != 0)
      for (sunindextype i = 0; i < k; ++i) b[i] -= column_k[i] * bk;
  }
}

// Band LU with partial pivoting (LAPACK's dgbtf2 in SUNDIALS's storage): column j holds rows
// j - s_mu .. j + ml at offsets 0 .. s_mu + ml, the diagonal at s_mu; the rows above mu are the
// room the interchanges fill. Stores the negated multipliers below the diagonal. Returns 0, or
// k + 1 for a zero pivot in column k; `upper` receives U's actual upper bandwidth: mu without
// interchanges (CVODE's I - gamma J nearly always), so the substitution skips the empty rows.
sunindextype band_factor(SUNMatrix matrix, sunindextype* pivots, sunindextype& upper) {
  const sunindextype n = SM_COLUMNS_B(matrix), ml = SM_LBAND_B(matrix), smu = SM_SUBAND_B(matrix),
                     ldim = SM_LDIM_B(matrix);
  double* data = SM_DATA_B(matrix);
  upper = std::min(SM_UBAND_B(matrix), n - 1);
  for (sunindextype k = 0; k < n; ++k) {
    double* diagonal_k = data + k * ldim + smu;  // diagonal_k[i - k] is row i of column k
    const sunindextype below = std::min(n - 1, k + ml) - k;
    sunindextype p = 0;
    for (sunindextype i = 1; i <= below; ++i)
      if (std::abs(diagonal_k[i]) > std::abs(diagonal_k[p])) p = i;
    pivots[k] = k + p;
    if (diagonal_k[p] == 0) return k + 1;
    // Row k + p becomes row k: its entries reach column k + p + mu.
    upper = std::min(std::max(upper, p + SM_UBAND_B(matrix)), smu);
    if (p != 0) std::swap(diagonal_k[p], diagonal_k[0]);
    const double negative_inverse = -1.0 / diagonal_k[0];
    for (sunindextype i = 1; i <= below; ++i) diagonal_k[i] *= negative_inverse;
    const sunindextype last_column = std::min(n - 1, k + upper);
    for (sunindextype j = k + 1; j <= last_column; ++j) {
      double* row_k_of_j = data + j * ldim + smu - (j - k);  // row_k_of_j[i - k] is row i of column j
      if (p != 0) std::swap(row_k_of_j[p], row_k_of_j[0]);
      const double t = row_k_of_j[0];
      if (t == 0) continue;
      for (sunindextype i = 1; i <= below; ++i) row_k_of_j[i] += t * diagonal_k[i];
    }
  }
  return 0;
}

void band_substitute(SUNMatrix matrix, const sunindextype* pivots, sunindextype upper, double* b) {
  const sunindextype n = SM_COLUMNS_B(matrix), ml = SM_LBAND_B(matrix), smu = SM_SUBAND_B(matrix),
                     ldim = SM_LDIM_B(matrix);
  const double* data = SM_DATA_B(matrix);
  for (sunindextype k = 0; k < n; ++k) {
    if (pivots[k] != k) std::swap(b[k], b[pivots[k]]);
    const double bk = b[k];
    const double* diagonal_k = data + k * ldim + smu;
    const sunindextype below = std::min(n - 1, k + ml) - k;
    for (sunindextype i = 1; i <= below; ++i) b[k + i] += diagonal_k[i] * bk;
  }
  for (sunindextype k = n - 1; k >= 0; --k) {
    const double* diagonal_k = data + k * ldim + smu;
    b[k] /= diagonal_k[0];
    const double bk = b[k];
    const sunindextype above = std::min(k, upper);
    for (sunindextype i = 1; i <= above; ++i) b[k - i] -= diagonal_k[-i] * bk;
  }
}

}  // namespace

void install(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = linear_sum;
  o->nvconst = constant;
  o->nvprod = product;
  o->nvdiv = divide;
  o->nvscale = scale;
  o->nvabs = absolute;
  o->nvinv = inverse;
  o->nvaddconst = add_constant;
  o->nvdotprod = dot;
  o->nvmaxnorm = max_norm;
  o->nvwrmsnorm = wrms_norm;
  o->nvwrmsnormmask = wrms_norm_masked;
  o->nvmin = minimum;
  o->nvwl2norm = weighted_l2_norm;
  o->nvl1norm = l1_norm;
  o->nvcompare = compare;
  o->nvinvtest = inverse_test;
  o->nvconstrmask = constraint_mask;
  o->nvminquotient = min_quotient;
  o->nvlinearcombination = linear_combination;
  o->nvscaleaddmulti = scale_add_multi;
  o->nvdotprodmulti = dot_multi;
  o->nvdotprodlocal = dot;
  o->nvmaxnormlocal = max_norm;
  o->nvminlocal = minimum;
  o->nvl1normlocal = l1_norm;
  o->nvinvtestlocal = inverse_test;
  o->nvconstrmasklocal = constraint_mask;
  o->nvminquotientlocal = min_quotient;
  o->nvwsqrsumlocal = weighted_square_sum;
  o->nvwsqrsummasklocal = weighted_square_sum_masked;
}

SUNMatrix dense_matrix(sunindextype n, SUNContext context) { return with_dense_kernels(SUNDenseMatrix(n, n, context)); }

SUNMatrix band_matrix(sunindextype n, sunindextype half_width, SUNContext context) {
  return with_band_kernels(SUNBandMatrix(n, half_width, half_width, context));
}

SUNLinearSolver dense_solver(sunindextype n, sunindextype active, SUNContext context) {
  SUNLinearSolver s = new_direct_solver(n, active, context);
  if (!s) return nullptr;
  s->ops->setup = [](SUNLinearSolver self, SUNMatrix a) {
    DirectSolver& c = solver_of(self);
    if (SUNMatGetID(a) != SUNMATRIX_DENSE || SM_ROWS_D(a) != c.n || SM_COLUMNS_D(a) != c.n) return SUNLS_ILL_INPUT;
    c.last_flag = dense_factor(SM_DATA_D(a), c.n, c.active, c.pivots.data());
    return c.last_flag > 0 ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;  // a zero pivot: CVODE retries with a new matrix
  };
  s->ops->solve = [](SUNLinearSolver self, SUNMatrix a, N_Vector x, N_Vector b, realtype) {
    DirectSolver& c = solver_of(self);
    double* v = N_VGetArrayPointer(x);
    if (const double* from = N_VGetArrayPointer(b); from != v) std::copy_n(from, c.n, v);
    const double* m = SM_DATA_D(a);
    dense_substitute(m, c.n, c.active, c.pivots.data(), v);
    for (sunindextype i = c.active; i < c.n; ++i) {  // the tail: x_i = b_i - sum_j C_ij x_j (unit diagonal)
      double sum = v[i];
      for (sunindextype j = 0; j < c.active; ++j) sum -= m[j * c.n + i] * v[j];
      v[i] = sum / m[i * c.n + i];
    }
    c.last_flag = 0;
    return SUNLS_SUCCESS;
  };
  return s;
}

SUNLinearSolver band_solver(SUNContext context) {
  SUNLinearSolver s = new_direct_solver(0, 0, context);
  if (!s) return nullptr;
  s->ops->setup = [](SUNLinearSolver self, SUNMatrix a) {
    DirectSolver& c = solver_of(self);
    if (SUNMatGetID(a) != SUNMATRIX_BAND ||
        SM_SUBAND_B(a) < std::min(SM_COLUMNS_B(a) - 1, SM_UBAND_B(a) + SM_LBAND_B(a)))
      return SUNLS_ILL_INPUT;  // no room for the interchanges' fill
    c.n = SM_COLUMNS_B(a);
    c.pivots.resize(static_cast<std::size_t>(c.n));
    c.last_flag = band_factor(a, c.pivots.data(), c.upper);
    return c.last_flag > 0 ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
  };
  s->ops->solve = [](SUNLinearSolver self, SUNMatrix a, N_Vector x, N_Vector b, realtype) {
    DirectSolver& c = solver_of(self);
    double* v = N_VGetArrayPointer(x);
    if (const double* from = N_VGetArrayPointer(b); from != v) std::copy_n(from, c.n, v);
    band_substitute(a, c.pivots.data(), c.upper, v);
    c.last_flag = 0;
    return SUNLS_SUCCESS;
  };
  return s;
}

}  // namespace gerosim::solver::sundials_kernels
