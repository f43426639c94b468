// The fixed-size LU of CVODE's Newton systems (twin/dynamics/src/fixed_dense_solver.cpp) against Eigen's
// full-pivoting LU as a second implementation, on matrices shaped like the twin's I - gamma J, and against
// SUNDIALS' denseGETRF, whose algorithm it claims to follow.

#include <array>
#include <cmath>
#include <random>
#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <sundials/sundials_dense.h>
#include "fixed_dense_solver.hpp"

namespace tt::dynamics::detail {
namespace {

template <int N>
void expect_solves_like_eigen(unsigned seed, double scale_spread) {
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // I - gamma J with a J whose rows span 10^(3 scale_spread) (pressure rows next to position rows), plus a
  // permutation so that pivoting is needed (a small diagonal).
  Matrix j;
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) j(r, c) = u(rng) * std::pow(10.0, scale_spread * (r % 4 - 1.5));
  Matrix a = Matrix::Identity() - 1e-3 * j;
  a.row(0).swap(a.row(N / 2));
  Vector b;
  for (int r = 0; r < N; ++r) b[r] = u(rng);
  FixedLu<N> lu;
  ASSERT_EQ(lu.factor(a.data()), 0);
  Vector x = b;
  lu.solve(x.data());
  const Vector reference = a.fullPivLu().solve(b);
  const double condition = a.norm() * a.inverse().norm();
  EXPECT_LT((x - reference).norm(), 1e-14 * condition * reference.norm());
  EXPECT_LT((a * x - b).norm(), 1e-13 * a.norm() * x.norm());
}

TEST(FixedDenseSolver, SolvesTheHydraulicSizeLikeEigen) {
  for (unsigned seed = 1; seed <= 20; ++seed) expect_solves_like_eigen<22>(seed, seed % 2 == 0 ? 1.0 : 3.0);
}

TEST(FixedDenseSolver, FactorsBitForBitAsSundialsDenseGetrf) {
  constexpr int N = 22;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    // A general matrix (no dominant diagonal), so that nearly every column pivots.
    Eigen::Matrix<double, N, N> a;
    for (int r = 0; r < N; ++r)
      for (int c = 0; c < N; ++c) a(r, c) = u(rng) * std::pow(10.0, 3.0 * (r % 4 - 1.5));
    Eigen::Matrix<double, N, N> reference = a;
    std::array<double*, N> columns{};
    for (int c = 0; c < N; ++c) columns[c] = reference.col(c).data();
    std::array<sunindextype, N> pivot{};
    ASSERT_EQ(SUNDlsMat_denseGETRF(columns.data(), N, N, pivot.data()), 0);
    FixedLu<N> lu;
    ASSERT_EQ(lu.factor(a.data()), 0);
    int interchanges = 0;
    for (int k = 0; k < N; ++k) {
      EXPECT_EQ(lu.pivot[k], pivot[k]) << "step " << k;
      if (pivot[k] != k) ++interchanges;
    }
    EXPECT_GT(interchanges, N / 2);
    for (int k = 0; k < N * N; ++k) EXPECT_EQ(lu.lu[k], reference.data()[k]) << "element " << k;
    // The solves differ only by the reciprocal multiplications in the back substitution.
    Eigen::Matrix<double, N, 1> b;
    for (int r = 0; r < N; ++r) b[r] = u(rng);
    Eigen::Matrix<double, N, 1> x = b, x_sundials = b;
    lu.solve(x.data());
    SUNDlsMat_denseGETRS(columns.data(), N, pivot.data(), x_sundials.data());
    EXPECT_LT((x - x_sundials).norm(), 1e-12 * x_sundials.norm());  // measured up to 3e-15
  }
}

TEST(FixedDenseSolver, ReportsTheColumnOfAnExactlySingularMatrix) {
  Eigen::Matrix<double, 22, 22> a = Eigen::Matrix<double, 22, 22>::Identity();
  a.col(4).setZero();  // no pivot in column 4 (0-based): SUNDIALS' convention returns k + 1
  FixedLu<22> lu;
  EXPECT_EQ(lu.factor(a.data()), 5);
}

}  // namespace
}  // namespace tt::dynamics::detail
