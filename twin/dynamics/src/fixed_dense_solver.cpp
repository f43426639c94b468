#include "fixed_dense_solver.hpp"

#include <cmath>
#include <new>
#include <type_traits>
#include <utility>
#include <Eigen/LU>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace tt::dynamics::detail {

namespace {

// Step K of the factorisation and of the two substitutions as templates over K, so that every loop has a
// compile-time trip count (the compiler unrolls and vectorises them; with run-time bounds the 22 x 22 solve
// cost three times as much). `lu` is column-major N x N.

template <int N, int K>
int factor_step(double* lu, int* pivot, double* inverse_diagonal) {
  if constexpr (K == N) {
    return 0;
  } else {
    double* column_k = lu + K * N;
    int p = K;
    double largest = std::abs(column_k[K]);
    for (int i = K + 1; i < N; ++i) {
      if (std::abs(column_k[i]) > largest) {
        largest = std::abs(column_k[i]);
        p = i;
      }
    }
    pivot[K] = p;
    if (column_k[p] == 0.0) return K + 1;
    if (p != K)
      for (int j = 0; j < N; ++j) std::swap(lu[j * N + p], lu[j * N + K]);
    const double inverse = 1.0 / column_k[K];
    inverse_diagonal[K] = inverse;
    for (int i = K + 1; i < N; ++i) column_k[i] *= inverse;
    for (int j = K + 1; j < N; ++j) {
      double* column_j = lu + j * N;
      const double u_kj = column_j[K];
      if (u_kj != 0.0)
        for (int i = K + 1; i < N; ++i) column_j[i] -= column_k[i] * u_kj;
    }
    return factor_step<N, K + 1>(lu, pivot, inverse_diagonal);
  }
}

template <int N, int K>
void forward_step(const double* lu, double* b) {  // L y = P b, L unit lower
  if constexpr (K < N - 1) {
    const double b_k = b[K];
    for (int i = K + 1; i < N; ++i) b[i] -= lu[K * N + i] * b_k;
    forward_step<N, K + 1>(lu, b);
  }
}

// U x = y, K from N - 1 down to 0. The diagonal's reciprocals from the factorisation: a division on this
// dependency chain would cost its full latency 22 times per solve.
template <int N, int K>
void backward_step(const double* lu, const double* inverse_diagonal, double* b) {
  if constexpr (K >= 0) {
    b[K] *= inverse_diagonal[K];
    const double b_k = b[K];
    for (int i = 0; i < K; ++i) b[i] -= lu[K * N + i] * b_k;
    backward_step<N, K - 1>(lu, inverse_diagonal, b);
  }
}

}  // namespace

template <int N>
int FixedLu<N>::factor(const double* a) {
  std::array<double, N * N> work{};  // a local: provably not aliased by `a`
  for (int k = 0; k < N * N; ++k) work[k] = a[k];
  const int flag = factor_step<N, 0>(work.data(), pivot.data(), inverse_diagonal.data());
  lu = work;
  return flag;
}

template <int N>
void FixedLu<N>::solve(double* b) const {
  std::array<double, N> x{};  // a local: provably not aliased by the factors
  for (int k = 0; k < N; ++k) x[k] = b[k];
  for (int k = 0; k < N; ++k)
    if (pivot[k] != k) std::swap(x[k], x[pivot[k]]);
  forward_step<N, 0>(lu.data(), x.data());
  backward_step<N, N - 1>(lu.data(), inverse_diagonal.data(), x.data());
  for (int k = 0; k < N; ++k) b[k] = x[k];
}

template struct FixedLu<22>;

namespace {

// The 13-state systems (rigid and servo actuators) keep Eigen's PartialPivLU, the solver their results were
// computed with when the checked-in recordings were made (tests/record/data, compared to 1e-7 relative): a
// different LU rounds differently, CVODE then picks other steps, and the states move at the tolerance level.
// Those models run at 250x real time and more; the 22-state hydraulic system is the one that needs FixedLu.
template <int N>
struct EigenLu {
  Eigen::PartialPivLU<Eigen::Matrix<double, N, N>> lu{};

  int factor(const double* a) {
    lu.compute(Eigen::Map<const Eigen::Matrix<double, N, N>>(a));
    const auto& factors = lu.matrixLU();
    for (int i = 0; i < N; ++i)
      if (factors(i, i) == 0.0) return i + 1;
    return 0;
  }
  void solve(const double* b, double* x) const {
    Eigen::Map<Eigen::Matrix<double, N, 1>> out(x);
    out = lu.solve(Eigen::Map<const Eigen::Matrix<double, N, 1>>(b));
  }
};

template <int N>
struct Fixed {
  FixedLu<N> lu{};

  int factor(const double* a) { return lu.factor(a); }
  void solve(const double* b, double* x) const {
    if (x != b)
      for (int i = 0; i < N; ++i) x[i] = b[i];
    lu.solve(x);
  }
};

template <int N>
struct Content {
  std::conditional_t<N == 22, Fixed<N>, EigenLu<N>> factors{};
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
  // SUNDenseMatrix stores columns contiguously (column-major, as both factorisations expect).
  c->last_flag = c->factors.factor(SUNDenseMatrix_Data(a));
  // Singular: recoverable, CVODE retries with another step size.
  return c->last_flag == 0 ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
}

template <int N>
int solve(SUNLinearSolver s, SUNMatrix /*a*/, N_Vector x, N_Vector b, double /*tol*/) {
  content<N>(s)->factors.solve(N_VGetArrayPointer(b), N_VGetArrayPointer(x));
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

SUNLinearSolver make_fixed_dense_solver(int n, SUNContext context) {
  switch (n) {
    case 13: return make<13>(context);
    case 22: return make<22>(context);
    default: return nullptr;
  }
}

}  // namespace tt::dynamics::detail
