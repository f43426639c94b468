#pragma once
// A direct dense linear solver for CVODE's Newton systems (I - gamma J) x = b, by Eigen's partial-pivoting LU
// of the fixed sizes of our state vectors. SUNDIALS' own dense solver spends most of its time in loop
// overhead at these sizes (13 and 22); a fixed-size LU is unrolled by the compiler. Private to tt_dynamics.

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

namespace tt::dynamics::detail {

/// A solver for n x n SUNDenseMatrix systems, or nullptr when n is not one of the supported sizes.
[[nodiscard]] SUNLinearSolver make_eigen_dense_solver(int n, SUNContext context);

}  // namespace tt::dynamics::detail
