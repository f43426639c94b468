#include "compiled_sundials_ops.hpp"

#include <algorithm>
#include <cmath>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace tt::dynamics::detail {

namespace {

// ---- vectors. Every kernel follows the SUNDIALS 6.4 serial kernel of the same name (nvector_serial.c),
// including its special cases where they change the rounding (a == b in linear_sum), so results are identical.

sunindextype size(N_Vector v) { return NV_LENGTH_S(v); }
double* at(N_Vector v) { return NV_DATA_S(v); }

// body(i) for i in [0, n); the twin's two state sizes get loops of a compile-time length, which the compiler
// unrolls and vectorises (the predictor alone makes up to 15 linear sums per step).
template <class Body>
inline void for_each_index(sunindextype n, Body&& body) {
  switch (n) {
    case 13:
      for (sunindextype i = 0; i < 13; ++i) body(i);
      break;
    case 22:
      for (sunindextype i = 0; i < 22; ++i) body(i);
      break;
    default:
      for (sunindextype i = 0; i < n; ++i) body(i);
  }
}

void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  const double* yd = at(y);
  double* zd = at(z);
  // SUNDIALS factors out a common scale (VScaleSum, VScaleDiff); its other special cases (a or b = +-1, axpy)
  // round exactly as the general formula does.
  if (a == b) {
    for_each_index(n, [&](sunindextype i) { zd[i] = a * (xd[i] + yd[i]); });
  } else if (a == -b) {
    for_each_index(n, [&](sunindextype i) { zd[i] = a * (xd[i] - yd[i]); });
  } else {
    for_each_index(n, [&](sunindextype i) { zd[i] = a * xd[i] + b * yd[i]; });
  }
}

void constant(double c, N_Vector z) { std::fill_n(at(z), size(z), c); }

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  const double* yd = at(y);
  double* zd = at(z);
  for_each_index(n, [&](sunindextype i) { zd[i] = xd[i] * yd[i]; });
}

void div(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  const double* yd = at(y);
  double* zd = at(z);
  for_each_index(n, [&](sunindextype i) { zd[i] = xd[i] / yd[i]; });
}

void scale(double c, N_Vector x, N_Vector z) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  double* zd = at(z);
  for_each_index(n, [&](sunindextype i) { zd[i] = c * xd[i]; });
}

void absolute(N_Vector x, N_Vector z) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  double* zd = at(z);
  for_each_index(n, [&](sunindextype i) { zd[i] = std::abs(xd[i]); });
}

void inverse(N_Vector x, N_Vector z) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  double* zd = at(z);
  for_each_index(n, [&](sunindextype i) { zd[i] = 1.0 / xd[i]; });
}

void add_constant(N_Vector x, double b, N_Vector z) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  double* zd = at(z);
  for_each_index(n, [&](sunindextype i) { zd[i] = xd[i] + b; });
}

double dot(N_Vector x, N_Vector y) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  const double* yd = at(y);
  double sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}

double max_norm(N_Vector x) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  double max = 0.0;
  for (sunindextype i = 0; i < n; ++i)
    if (std::abs(xd[i]) > max) max = std::abs(xd[i]);
  return max;
}

double weighted_square_sum(N_Vector x, N_Vector w) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  const double* wd = at(w);
  double sum = 0.0;
  for_each_index(n, [&](sunindextype i) {
    const double p = xd[i] * wd[i];
    sum += p * p;
  });
  return sum;
}

double weighted_square_sum_mask(N_Vector x, N_Vector w, N_Vector id) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  const double* wd = at(w);
  const double* idd = at(id);
  double sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    if (idd[i] > 0.0) {
      const double p = xd[i] * wd[i];
      sum += p * p;
    }
  }
  return sum;
}

double wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(weighted_square_sum(x, w) / static_cast<double>(size(x)));
}

double wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(weighted_square_sum_mask(x, w, id) / static_cast<double>(size(x)));
}

double minimum(N_Vector x) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  double min = xd[0];
  for (sunindextype i = 1; i < n; ++i)
    if (xd[i] < min) min = xd[i];
  return min;
}

double wl2_norm(N_Vector x, N_Vector w) { return std::sqrt(weighted_square_sum(x, w)); }

double l1_norm(N_Vector x) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  double sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) sum += std::abs(xd[i]);
  return sum;
}

void compare(double c, N_Vector x, N_Vector z) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  double* zd = at(z);
  for_each_index(n, [&](sunindextype i) { zd[i] = std::abs(xd[i]) >= c ? 1.0 : 0.0; });
}

sunbooleantype inverse_test(N_Vector x, N_Vector z) {
  const sunindextype n = size(x);
  const double* xd = at(x);
  double* zd = at(z);
  sunbooleantype no_zero = SUNTRUE;
  for (sunindextype i = 0; i < n; ++i) {
    if (xd[i] == 0.0)
      no_zero = SUNFALSE;
    else
      zd[i] = 1.0 / xd[i];
  }
  return no_zero;
}

// The fused operations as SUNDIALS' generic fallbacks compute them (sundials_nvector.c, fused operations
// disabled, the serial vector's default): a scale, then one linear sum per further term, in that order.
int linear_combination(int nvec, double* c, N_Vector* x, N_Vector z) {
  scale(c[0], x[0], z);
  for (int i = 1; i < nvec; ++i) linear_sum(c[i], x[i], 1.0, z, z);
  return 0;
}

int scale_add_multi(int nvec, double* a, N_Vector x, N_Vector* y, N_Vector* z) {
  for (int i = 0; i < nvec; ++i) linear_sum(a[i], x, 1.0, y[i], z[i]);
  return 0;
}

// ---- dense matrices (column-major, SUNMatrixContent_Dense), as sunmatrix_dense.c.

SUNMatrix clone_matrix(SUNMatrix a) {
  SUNMatrix b = SUNDenseMatrix(SUNDenseMatrix_Rows(a), SUNDenseMatrix_Columns(a), a->sunctx);
  if (b != nullptr) use_compiled_matrix_ops(b);
  return b;
}

int zero_matrix(SUNMatrix a) {
  std::fill_n(SUNDenseMatrix_Data(a), SUNDenseMatrix_LData(a), 0.0);
  return SUNMAT_SUCCESS;
}

// SUNDIALS' SMCompatible_Dense: b is dense and of a's shape (a is ours, so dense).
bool compatible(SUNMatrix a, SUNMatrix b) {
  return SUNMatGetID(b) == SUNMATRIX_DENSE && SUNDenseMatrix_Rows(a) == SUNDenseMatrix_Rows(b) &&
         SUNDenseMatrix_Columns(a) == SUNDenseMatrix_Columns(b);
}

int copy_matrix(SUNMatrix a, SUNMatrix b) {
  if (!compatible(a, b)) return SUNMAT_ILL_INPUT;
  std::copy_n(SUNDenseMatrix_Data(a), SUNDenseMatrix_LData(a), SUNDenseMatrix_Data(b));
  return SUNMAT_SUCCESS;
}

// A = c A + I
int scale_add_identity(double c, SUNMatrix a) {
  const sunindextype rows = SUNDenseMatrix_Rows(a);
  const sunindextype columns = SUNDenseMatrix_Columns(a);
  double* d = SUNDenseMatrix_Data(a);
  for (sunindextype j = 0; j < columns; ++j) {
    double* column = d + j * rows;
    for (sunindextype i = 0; i < rows; ++i) column[i] *= c;
    if (j < rows) column[j] += 1.0;
  }
  return SUNMAT_SUCCESS;
}

// A = c A + B
int scale_add(double c, SUNMatrix a, SUNMatrix b) {
  if (!compatible(a, b)) return SUNMAT_ILL_INPUT;
  double* ad = SUNDenseMatrix_Data(a);
  const double* bd = SUNDenseMatrix_Data(b);
  const sunindextype n = SUNDenseMatrix_LData(a);
  for (sunindextype i = 0; i < n; ++i) ad[i] = c * ad[i] + bd[i];
  return SUNMAT_SUCCESS;
}

}  // namespace

void use_compiled_vector_ops(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = prod;
  ops->nvdiv = div;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = add_constant;
  ops->nvdotprod = dot;
  ops->nvmaxnorm = max_norm;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvwrmsnormmask = wrms_norm_mask;
  ops->nvmin = minimum;
  ops->nvwl2norm = wl2_norm;
  ops->nvl1norm = l1_norm;
  ops->nvcompare = compare;
  ops->nvinvtest = inverse_test;
  // nvconstrmask and nvminquotient (inequality constraints, unused by the twin) stay SUNDIALS'.
  ops->nvlinearcombination = linear_combination;
  ops->nvscaleaddmulti = scale_add_multi;
  // The remaining fused and vector-array operations: SUNDIALS' generic fallbacks, which loop over the
  // single-vector operations above.
  ops->nvdotprodmulti = nullptr;
  ops->nvlinearsumvectorarray = nullptr;
  ops->nvscalevectorarray = nullptr;
  ops->nvconstvectorarray = nullptr;
  ops->nvwrmsnormvectorarray = nullptr;
  ops->nvwrmsnormmaskvectorarray = nullptr;
  ops->nvscaleaddmultivectorarray = nullptr;
  ops->nvlinearcombinationvectorarray = nullptr;
  ops->nvdotprodlocal = dot;
  ops->nvmaxnormlocal = max_norm;
  ops->nvminlocal = minimum;
  ops->nvl1normlocal = l1_norm;
  ops->nvinvtestlocal = inverse_test;
  ops->nvwsqrsumlocal = weighted_square_sum;
  ops->nvwsqrsummasklocal = weighted_square_sum_mask;
}

void use_compiled_matrix_ops(SUNMatrix a) {
  SUNMatrix_Ops ops = a->ops;
  ops->clone = clone_matrix;
  ops->zero = zero_matrix;
  ops->copy = copy_matrix;
  ops->scaleadd = scale_add;
  ops->scaleaddi = scale_add_identity;
}

}  // namespace tt::dynamics::detail
