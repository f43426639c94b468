#pragma once
// Our own, optimised kernels for the vector and dense-matrix operations CVODE calls on every step, put into the
// operation tables of SUNDIALS' serial N_Vector and dense SUNMatrix objects. The data layout stays SUNDIALS'
// (N_VectorContent_Serial, SUNMatrixContent_Dense), so N_VGetArrayPointer, SUNDenseMatrix_Data and CVODE's
// difference-quotient Jacobian work unchanged.
//
// Why: Debian 12's libsundials (6.4.1+dfsg1-3) is built without optimisation (-O0: every local lives on the
// stack). Its vector kernels took half of the hydraulic twin's run time on 22-element vectors (callgrind,
// twin/dynamics/README.md "Integration"); the same loops compiled here with the project's flags cost a tenth.
// Each kernel computes exactly what the SUNDIALS serial one does, in the same order of operations, so the
// results are bit for bit the same (tests/dynamics/sundials_ops_test.cpp checks that against SUNDIALS).
// Private to tt_dynamics.

#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nvector.h>

namespace tt::dynamics::detail {

/// Replaces the operations of a serial vector (N_VNew_Serial) by the compiled kernels. Vectors cloned from it
/// afterwards (CVODE clones all its work vectors from the initial-condition vector) inherit them.
void use_compiled_vector_ops(N_Vector serial_vector);

/// The same for a dense matrix (SUNDenseMatrix); its clones (CVODE's saved Jacobian) get them as well.
void use_compiled_matrix_ops(SUNMatrix dense_matrix);

}  // namespace tt::dynamics::detail
