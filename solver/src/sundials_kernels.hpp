#pragma once
// Vector, matrix and direct linear-solver kernels for CVODE, compiled with the project.
//
// Why: Debian 12's SUNDIALS 6.4.1 is built without optimisation (every local lives on the stack;
// `objdump -d` of N_VWSqrSumLocal_Serial shows it), and on G78 its serial vector kernels, dense
// and band LU and matrix copies took 43 % of a fixed-rotor solve and 57 % of a delivery-line one
// (perf). CVODE reaches all of them through the ops tables of the vectors, matrices and linear
// solvers it is given (clones copy the tables), so installing these kernels there changes no
// algorithm: the same operations, in the same order per element, at -O2.
#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

namespace gerosim::solver::sundials_kernels {

/// Installs the kernels in a serial vector's ops table (every later clone inherits them).
void install(N_Vector serial_vector);

/// A dense or band SUNMatrix whose zero, copy, scale-add-identity and clone are the kernels.
SUNMatrix dense_matrix(sunindextype n, SUNContext context);
SUNMatrix band_matrix(sunindextype n, sunindextype half_width, SUNContext context);

/// LU with partial pivoting of a dense matrix's leading active x active block; the states after
/// it are a passive tail (zero Jacobian columns, so the Newton matrix is [[A, 0], [C, I]]) and
/// follow by substitution. active == n: an ordinary dense solver.
SUNLinearSolver dense_solver(sunindextype n, sunindextype active, SUNContext context);

/// LU with partial pivoting in SUNDIALS's band storage (the factor's upper band in the extra
/// rows the band matrix keeps for it).
SUNLinearSolver band_solver(SUNContext context);

}  // namespace gerosim::solver::sundials_kernels
