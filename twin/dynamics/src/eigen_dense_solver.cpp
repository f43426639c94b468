#include "eigen_dense_solver.hpp"

#include <new>
#include <Eigen/LU>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace tt::dynamics::detail {

namespace {

template <int N>
struct Content {
  Eigen::PartialPivLU<Eigen::Matrix<double, N, N>> lu{};
  sunindextype last_flag{0};
};

template <int N>
Content<N>* content(SUNLinearSolver s) {
  return static_cast<Content<N>*>(s->content);
}

SUNLinearSolver_Type get_type(SUNLinearSolver /*s*/) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID get_id(SUNLinearSolver /*s*/) { return SUNLINEARSOLVER_CUSTOM; }
int initialize(SUNLinearSolver /*s*/) { return SUNLS_SUCCESS; }

template <int N>
int setup(SUNLinearSolver s, SUNMatrix a) {
  if (SUNDenseMatrix_Rows(a) != N || SUNDenseMatrix_Columns(a) != N) return SUNLS_ILL_INPUT;
  Content<N>* c = content<N>(s);
  // SUNDenseMatrix stores columns contiguously: Eigen's default (column-major) layout.
  c->lu.compute(Eigen::Map<const Eigen::Matrix<double, N, N>>(SUNDenseMatrix_Data(a)));
  const auto& lu = c->lu.matrixLU();
  for (int i = 0; i < N; ++i) {
    if (lu(i, i) == 0.0) {  // singular: recoverable, CVODE retries with another step size
      c->last_flag = i + 1;
      return SUNLS_LUFACT_FAIL;
    }
  }
  c->last_flag = 0;
  return SUNLS_SUCCESS;
}

template <int N>
int solve(SUNLinearSolver s, SUNMatrix /*a*/, N_Vector x, N_Vector b, double /*tol*/) {
  Eigen::Map<Eigen::Matrix<double, N, 1>> xv(N_VGetArrayPointer(x));
  xv = content<N>(s)->lu.solve(Eigen::Map<const Eigen::Matrix<double, N, 1>>(N_VGetArrayPointer(b)));
  return SUNLS_SUCCESS;
}

template <int N>
sunindextype last_flag(SUNLinearSolver s) {
  return content<N>(s)->last_flag;
}

template <int N>
int free_solver(SUNLinearSolver s) {
  if (s == nullptr) return SUNLS_SUCCESS;
  delete content<N>(s);
  s->content = nullptr;
  SUNLinSolFreeEmpty(s);
  return SUNLS_SUCCESS;
}

template <int N>
SUNLinearSolver make(SUNContext context) {
  SUNLinearSolver s = SUNLinSolNewEmpty(context);
  if (s == nullptr) return nullptr;
  s->content = new (std::nothrow) Content<N>();
  if (s->content == nullptr) {
    SUNLinSolFreeEmpty(s);
    return nullptr;
  }
  s->ops->gettype = get_type;
  s->ops->getid = get_id;
  s->ops->initialize = initialize;
  s->ops->setup = setup<N>;
  s->ops->solve = solve<N>;
  s->ops->lastflag = last_flag<N>;
  s->ops->free = free_solver<N>;
  return s;
}

}  // namespace

SUNLinearSolver make_eigen_dense_solver(int n, SUNContext context) {
  switch (n) {
    case 13: return make<13>(context);
    case 22: return make<22>(context);
    default: return nullptr;
  }
}

}  // namespace tt::dynamics::detail
