// The compiled vector and dense-matrix kernels (twin/dynamics/src/compiled_sundials_ops.cpp) against the
// SUNDIALS serial and dense implementations they replace: the same results bit for bit, including the
// coefficient special cases and the in-place (aliased) calls CVODE makes.

#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>
#include "compiled_sundials_ops.hpp"

namespace tt::dynamics::detail {
namespace {

constexpr sunindextype n = 22;  // the hydraulic twin's state size

class SundialsOps : public ::testing::Test {
 protected:
  SundialsOps() {
    if (SUNContext_Create(nullptr, &context_) != 0) throw std::runtime_error("SUNContext_Create failed");
    reference_ = N_VNew_Serial(n, context_);
    compiled_ = N_VNew_Serial(n, context_);
    use_compiled_vector_ops(compiled_);
  }
  ~SundialsOps() override {
    for (N_Vector v : owned_) N_VDestroy(v);
    N_VDestroy(reference_);
    N_VDestroy(compiled_);
    SUNContext_Free(&context_);
  }
  SundialsOps(const SundialsOps&) = delete;
  SundialsOps& operator=(const SundialsOps&) = delete;

  // A pair of vectors with the same random values (some negative, some zero, wide magnitudes), one with
  // SUNDIALS' operations and one with ours.
  std::pair<N_Vector, N_Vector> random_pair(bool positive = false) {
    N_Vector r = N_VClone(reference_);
    N_Vector c = N_VClone(compiled_);
    owned_.push_back(r);
    owned_.push_back(c);
    std::uniform_real_distribution<double> mantissa(positive ? 0.1 : -1.0, 1.0);
    std::uniform_int_distribution<int> exponent(-8, 8);
    for (sunindextype i = 0; i < n; ++i) {
      double value = mantissa(rng_) * std::pow(10.0, exponent(rng_));
      if (!positive && i % 7 == 3) value = 0.0;
      NV_Ith_S(r, i) = value;
      NV_Ith_S(c, i) = value;
    }
    return {r, c};
  }

  static void expect_identical(N_Vector r, N_Vector c) {
    for (sunindextype i = 0; i < n; ++i)
      EXPECT_EQ(NV_Ith_S(r, i), NV_Ith_S(c, i)) << "element " << i;  // exact: same operations, same order
  }

  SUNContext context_{nullptr};
  N_Vector reference_{nullptr};
  N_Vector compiled_{nullptr};
  std::vector<N_Vector> owned_{};
  std::mt19937 rng_{20261214};
};

// The coefficients for which SUNDIALS' linear sum takes a special path (axpy, sum, difference, common scale).
const std::array<std::pair<double, double>, 11> coefficient_cases{{{1.0, 1.0},
                                                                   {1.0, -1.0},
                                                                   {-1.0, 1.0},
                                                                   {-1.0, -1.0},
                                                                   {1.0, 0.37},
                                                                   {-0.37, 1.0},
                                                                   {-1.0, 2.5},
                                                                   {2.5, -1.0},
                                                                   {0.3, 0.3},
                                                                   {0.3, -0.3},
                                                                   {0.123456789, -7.5e-3}}};

TEST_F(SundialsOps, ClonesInheritTheCompiledOperations) {
  N_Vector clone = N_VClone(compiled_);
  EXPECT_EQ(clone->ops->nvlinearsum, compiled_->ops->nvlinearsum);
  EXPECT_NE(clone->ops->nvlinearsum, reference_->ops->nvlinearsum);
  N_VDestroy(clone);
}

TEST_F(SundialsOps, LinearSumMatchesSerialForEveryCoefficientCaseAndAliasing) {
  for (const auto& [a, b] : coefficient_cases) {
    SCOPED_TRACE(testing::Message() << "a = " << a << ", b = " << b);
    auto [xr, xc] = random_pair();
    auto [yr, yc] = random_pair();
    auto [zr, zc] = random_pair();
    N_VLinearSum(a, xr, b, yr, zr);
    N_VLinearSum(a, xc, b, yc, zc);
    expect_identical(zr, zc);
    N_VLinearSum(a, xr, b, yr, yr);  // z = y (CVODE's axpy use)
    N_VLinearSum(a, xc, b, yc, yc);
    expect_identical(yr, yc);
    N_VLinearSum(a, xr, b, yr, xr);  // z = x
    N_VLinearSum(a, xc, b, yc, xc);
    expect_identical(xr, xc);
  }
}

TEST_F(SundialsOps, ElementwiseOperationsMatchSerial) {
  auto [xr, xc] = random_pair();
  auto [pr, pc] = random_pair(true);
  auto [zr, zc] = random_pair();
  N_VConst(3.25, zr);
  N_VConst(3.25, zc);
  expect_identical(zr, zc);
  N_VProd(xr, pr, zr);
  N_VProd(xc, pc, zc);
  expect_identical(zr, zc);
  N_VDiv(xr, pr, zr);
  N_VDiv(xc, pc, zc);
  expect_identical(zr, zc);
  for (double c : {1.0, -1.0, 0.7}) {
    N_VScale(c, xr, zr);
    N_VScale(c, xc, zc);
    expect_identical(zr, zc);
  }
  N_VScale(0.7, zr, zr);  // in place
  N_VScale(0.7, zc, zc);
  expect_identical(zr, zc);
  N_VAbs(xr, zr);
  N_VAbs(xc, zc);
  expect_identical(zr, zc);
  N_VInv(pr, zr);
  N_VInv(pc, zc);
  expect_identical(zr, zc);
  N_VAddConst(xr, -0.5, zr);
  N_VAddConst(xc, -0.5, zc);
  expect_identical(zr, zc);
  N_VCompare(1e-3, xr, zr);
  N_VCompare(1e-3, xc, zc);
  expect_identical(zr, zc);
  N_VConst(-2.0, zr);
  N_VConst(-2.0, zc);
  EXPECT_EQ(N_VInvTest(xr, zr), N_VInvTest(xc, zc));  // x has zeros: false, z untouched there
  expect_identical(zr, zc);
  EXPECT_EQ(N_VInvTest(pr, zr), N_VInvTest(pc, zc));
  expect_identical(zr, zc);
}

TEST_F(SundialsOps, ReductionsMatchSerial) {
  auto [xr, xc] = random_pair();
  auto [wr, wc] = random_pair(true);
  auto [mr, mc] = random_pair();
  EXPECT_EQ(N_VDotProd(xr, wr), N_VDotProd(xc, wc));
  EXPECT_EQ(N_VMaxNorm(xr), N_VMaxNorm(xc));
  EXPECT_EQ(N_VWrmsNorm(xr, wr), N_VWrmsNorm(xc, wc));
  EXPECT_EQ(N_VWrmsNormMask(xr, wr, mr), N_VWrmsNormMask(xc, wc, mc));
  EXPECT_EQ(N_VMin(xr), N_VMin(xc));
  EXPECT_EQ(N_VWL2Norm(xr, wr), N_VWL2Norm(xc, wc));
  EXPECT_EQ(N_VL1Norm(xr), N_VL1Norm(xc));
  EXPECT_EQ(N_VWSqrSumLocal(xr, wr), N_VWSqrSumLocal(xc, wc));
  // And the norm is the norm: sqrt(mean((x w)^2)) by a second computation.
  double sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) sum += std::pow(NV_Ith_S(xc, i) * NV_Ith_S(wc, i), 2);
  EXPECT_NEAR(N_VWrmsNorm(xc, wc), std::sqrt(sum / n), 1e-14 * std::sqrt(sum / n));
}

TEST_F(SundialsOps, FusedOperationsMatchTheGenericFallbacks) {
  constexpr int terms = 5;  // BDF order 5: CVODE's longest combinations
  std::vector<N_Vector> xr(terms), xc(terms), yr(terms), yc(terms), zr(terms), zc(terms);
  for (int i = 0; i < terms; ++i) {
    std::tie(xr[i], xc[i]) = random_pair();
    std::tie(yr[i], yc[i]) = random_pair();
    std::tie(zr[i], zc[i]) = random_pair();
  }
  std::array<double, terms> c{1.0, -1.0, 0.25, 1.0 / 3.0, -7.0};
  auto [outr, outc] = random_pair();
  ASSERT_EQ(N_VLinearCombination(terms, c.data(), xr.data(), outr), 0);
  ASSERT_EQ(N_VLinearCombination(terms, c.data(), xc.data(), outc), 0);
  expect_identical(outr, outc);
  // In place on the first term, as CVODE's interpolation does.
  ASSERT_EQ(N_VLinearCombination(terms, c.data(), xr.data(), xr[0]), 0);
  ASSERT_EQ(N_VLinearCombination(terms, c.data(), xc.data(), xc[0]), 0);
  expect_identical(xr[0], xc[0]);
  ASSERT_EQ(N_VScaleAddMulti(terms, c.data(), xr[1], yr.data(), zr.data()), 0);
  ASSERT_EQ(N_VScaleAddMulti(terms, c.data(), xc[1], yc.data(), zc.data()), 0);
  for (int i = 0; i < terms; ++i) expect_identical(zr[i], zc[i]);
  ASSERT_EQ(N_VScaleAddMulti(terms, c.data(), xr[1], yr.data(), yr.data()), 0);  // in place
  ASSERT_EQ(N_VScaleAddMulti(terms, c.data(), xc[1], yc.data(), yc.data()), 0);
  for (int i = 0; i < terms; ++i) expect_identical(yr[i], yc[i]);
}

// The kernels have separate loops for the 13 states of the rigid and servo models, the 22 of the hydraulic one
// and any other length; the fixture above runs 22 only.
TEST(SundialsOpsSizes, LinearSumScaleAndNormMatchSerialAtTheOtherLengths) {
  SUNContext context{nullptr};
  ASSERT_EQ(SUNContext_Create(nullptr, &context), 0);
  std::mt19937 rng{13};
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  for (const sunindextype length : {sunindextype{13}, sunindextype{5}}) {
    SCOPED_TRACE(testing::Message() << "length " << length);
    std::array<N_Vector, 3> r{}, c{};  // x, y, z with SUNDIALS' operations and with ours
    for (int k = 0; k < 3; ++k) {
      r[k] = N_VNew_Serial(length, context);
      c[k] = N_VNew_Serial(length, context);
      use_compiled_vector_ops(c[k]);
    }
    auto fill = [&] {
      for (int k = 0; k < 3; ++k)
        for (sunindextype i = 0; i < length; ++i) NV_Ith_S(r[k], i) = NV_Ith_S(c[k], i) = value(rng);
    };
    auto expect_identical = [&](int k) {
      for (sunindextype i = 0; i < length; ++i) EXPECT_EQ(NV_Ith_S(r[k], i), NV_Ith_S(c[k], i)) << "element " << i;
    };
    for (const auto& [a, b] : coefficient_cases) {
      fill();
      N_VLinearSum(a, r[0], b, r[1], r[2]);
      N_VLinearSum(a, c[0], b, c[1], c[2]);
      expect_identical(2);
      N_VLinearSum(a, r[0], b, r[1], r[1]);
      N_VLinearSum(a, c[0], b, c[1], c[1]);
      expect_identical(1);
    }
    N_VScale(0.7, r[0], r[2]);
    N_VScale(0.7, c[0], c[2]);
    expect_identical(2);
    N_VAbs(r[1], r[1]);
    N_VAbs(c[1], c[1]);
    EXPECT_EQ(N_VWrmsNorm(r[0], r[1]), N_VWrmsNorm(c[0], c[1]));
    for (int k = 0; k < 3; ++k) {
      N_VDestroy(r[k]);
      N_VDestroy(c[k]);
    }
  }
  SUNContext_Free(&context);
}

TEST_F(SundialsOps, DenseMatrixOperationsMatchSunmatrixDense) {
  SUNMatrix ar = SUNDenseMatrix(n, n, context_);
  SUNMatrix ac = SUNDenseMatrix(n, n, context_);
  use_compiled_matrix_ops(ac);
  std::uniform_real_distribution<double> value(-2.0, 2.0);
  for (sunindextype k = 0; k < n * n; ++k) SUNDenseMatrix_Data(ar)[k] = SUNDenseMatrix_Data(ac)[k] = value(rng_);
  auto expect_same = [](SUNMatrix r, SUNMatrix c) {
    for (sunindextype k = 0; k < n * n; ++k) EXPECT_EQ(SUNDenseMatrix_Data(r)[k], SUNDenseMatrix_Data(c)[k]);
  };
  SUNMatrix br = SUNMatClone(ar);
  SUNMatrix bc = SUNMatClone(ac);
  EXPECT_EQ(bc->ops->scaleaddi, ac->ops->scaleaddi);  // CVODE's saved Jacobian is a clone
  ASSERT_EQ(SUNMatCopy(ar, br), SUNMAT_SUCCESS);
  ASSERT_EQ(SUNMatCopy(ac, bc), SUNMAT_SUCCESS);
  expect_same(br, bc);
  ASSERT_EQ(SUNMatScaleAddI(-0.0137, ar), SUNMAT_SUCCESS);  // I - gamma J
  ASSERT_EQ(SUNMatScaleAddI(-0.0137, ac), SUNMAT_SUCCESS);
  expect_same(ar, ac);
  ASSERT_EQ(SUNMatScaleAdd(0.5, ar, br), SUNMAT_SUCCESS);
  ASSERT_EQ(SUNMatScaleAdd(0.5, ac, bc), SUNMAT_SUCCESS);
  expect_same(ar, ac);
  ASSERT_EQ(SUNMatZero(ac), SUNMAT_SUCCESS);
  for (sunindextype k = 0; k < n * n; ++k) EXPECT_EQ(SUNDenseMatrix_Data(ac)[k], 0.0);
  SUNMatrix other = SUNDenseMatrix(n, n - 1, context_);
  EXPECT_NE(SUNMatCopy(bc, other), SUNMAT_SUCCESS);  // incompatible shapes are refused, not overrun
  for (SUNMatrix m : {ar, ac, br, bc, other}) SUNMatDestroy(m);
}

}  // namespace
}  // namespace tt::dynamics::detail
