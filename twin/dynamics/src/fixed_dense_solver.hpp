#pragma once
// A direct dense linear solver for CVODE's Newton systems (I - gamma J) x = b at the fixed sizes of our state
// vectors: for the hydraulic model's 22 states an LU with partial pivoting whose loop bounds are compile-time
// constants, so they unroll and vectorise. SUNDIALS' own dense solver (built at -O0 on Debian 12) and Eigen's
// PartialPivLU (which runs its dynamic-size blocked kernels even for a fixed-size matrix) cost two to three times
// as much at that size (callgrind, twin/dynamics/README.md "Integration"). The 13-state models keep Eigen's
// PartialPivLU (fixed_dense_solver.cpp says why). Private to tt_dynamics.

#include <array>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

namespace tt::dynamics::detail {

/// LU factors of an N x N column-major matrix, P A = L U, the algorithm of SUNDIALS' denseGETRF/denseGETRS
/// (right-looking, row interchanges over all columns, unit lower L stored below the diagonal), except that the
/// back substitution multiplies by the diagonal's reciprocals instead of dividing.
template <int N>
struct FixedLu {
  std::array<double, N * N> lu{};  ///< column-major, L below the diagonal, U on and above
  std::array<int, N> pivot{};      ///< row interchanged with row k at step k
  std::array<double, N> inverse_diagonal{};  ///< 1 / U_kk

  /// Factors `a` (column-major). Returns 0, or k + 1 when the pivot of column k is exactly zero (singular).
  int factor(const double* a);
  /// Solves A x = b in place (b becomes x) with the factors of the last successful factor().
  void solve(double* b) const;
};

extern template struct FixedLu<22>;

/// A solver for n x n SUNDenseMatrix systems, or nullptr when n is not one of the supported sizes.
[[nodiscard]] SUNLinearSolver make_fixed_dense_solver(int n, SUNContext context);

}  // namespace tt::dynamics::detail
