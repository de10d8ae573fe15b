// The block-tridiagonal LU against a dense LU of the same matrix: solutions,
// transposed solutions, pivoting across block rows, and the condition
// estimate.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/LU>

#include "flexcrank/hb/block_tridiagonal.h"

namespace flexcrank::hb {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Blocks {
  std::vector<MatrixXd> D, U, L;
  MatrixXd dense() const {
    std::vector<int> o{0};
    for (const MatrixXd& d : D) o.push_back(o.back() + static_cast<int>(d.rows()));
    MatrixXd A = MatrixXd::Zero(o.back(), o.back());
    for (size_t g = 0; g < D.size(); ++g) {
      A.block(o[g], o[g], D[g].rows(), D[g].cols()) = D[g];
      if (g + 1 < D.size()) {
        A.block(o[g], o[g + 1], U[g].rows(), U[g].cols()) = U[g];
        A.block(o[g + 1], o[g], L[g].rows(), L[g].cols()) = L[g];
      }
    }
    return A;
  }
};

// Random blocks of the given sizes; diagonal blocks scaled by `diagonal`
// (small: the pivots must come from the block row below).
Blocks random_blocks(const std::vector<int>& sizes, double diagonal, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  auto random = [&](int r, int c) {
    MatrixXd m(r, c);
    for (Eigen::Index i = 0; i < m.size(); ++i) m(i) = u(rng);
    return m;
  };
  Blocks b;
  for (size_t g = 0; g < sizes.size(); ++g) {
    b.D.push_back(diagonal * random(sizes[g], sizes[g]));
    if (g + 1 < sizes.size()) {
      b.U.push_back(random(sizes[g], sizes[g + 1]));
      b.L.push_back(random(sizes[g + 1], sizes[g]));
    }
  }
  return b;
}

// Agreement with the dense LU: both are backward stable, so their solutions
// differ by about eps times the condition number; 1e-9 relative leaves room
// for condition numbers up to ~1e6 (these random matrices measure ~1e2-1e4).
constexpr double kAgreement = 1e-9;

void expect_matches_dense(const Blocks& b, bool expect_fill) {
  BlockTridiagonalLU lu;
  lu.factor(b.D, b.U, b.L);
  const MatrixXd A = b.dense();
  const Eigen::PartialPivLU<MatrixXd> dense(A);
  MatrixXd rhs(A.rows(), 3);
  for (Eigen::Index i = 0; i < rhs.size(); ++i) rhs(i) = std::sin(static_cast<double>(i + 1));
  MatrixXd x = rhs;
  lu.solve(x);
  const MatrixXd ref = dense.solve(rhs);
  EXPECT_LT((x - ref).norm() / ref.norm(), kAgreement);
  MatrixXd xt = rhs;
  lu.solve_transpose(xt);
  const MatrixXd reft = dense.transpose().solve(rhs);
  EXPECT_LT((xt - reft).norm() / reft.norm(), kAgreement);
  EXPECT_EQ(lu.filled_blocks() > 0, expect_fill);
  // Both estimates are lower bounds of the true 1-norm rcond's reciprocal,
  // usually within a factor of 3 (Higham 1988): compare with the exact value.
  const double exact =
      1.0 / (A.cwiseAbs().colwise().sum().maxCoeff() * A.inverse().cwiseAbs().colwise().sum().maxCoeff());
  EXPECT_GE(lu.rcond_estimate(), exact * (1 - 1e-12));
  EXPECT_LT(lu.rcond_estimate(), 10 * exact);
}

TEST(BlockTridiagonalLU, MatchesADenseLU) {
  expect_matches_dense(random_blocks({5, 17, 17, 17, 11}, 8.0, 1), false);
  expect_matches_dense(random_blocks({1, 51, 51, 34}, 30.0, 2), false);  // the node-major layout at H = 8
  expect_matches_dense(random_blocks({7}, 1.0, 3), false);               // one block: a dense LU
}

TEST(BlockTridiagonalLU, PivotsAcrossBlockRowsWhereADiagonalBlockIsNearlySingular) {
  // A diagonal block singular to 1e-15 in a well-conditioned matrix (a
  // sub-structure resonance): eliminating without rows from below would
  // divide by it and lose ~15 digits; pivoting across block rows loses none.
  Blocks b = random_blocks({9, 9, 9, 9, 9, 9}, 1.0, 4);
  b.D[0].row(8) = b.D[0].row(0) * (1 + 1e-15);
  expect_matches_dense(b, true);
  // Diagonal blocks 1e-3 of the off-diagonal ones: rows from below win.
  expect_matches_dense(random_blocks({40, 33, 40}, 1e-3, 5), true);
}

TEST(BlockTridiagonalLU, ReportsASingularMatrix) {
  Blocks b = random_blocks({6, 6, 6}, 4.0, 6);
  // Row 2 of block row 1 (its entries are in L[0], D[1] and U[1]) zero: singular.
  b.L[0].row(2).setZero();
  b.D[1].row(2).setZero();
  b.U[1].row(2).setZero();
  BlockTridiagonalLU lu;
  lu.factor(b.D, b.U, b.L);
  EXPECT_LT(lu.pivot_ratio(), 1e-15);
  EXPECT_LT(lu.rcond_estimate(), 1e-15);
}

TEST(BlockTridiagonalLU, RefusesBlocksThatDoNotFit) {
  Blocks b = random_blocks({3, 4}, 1.0, 7);
  b.U[0] = MatrixXd::Zero(4, 3);
  BlockTridiagonalLU lu;
  EXPECT_THROW(lu.factor(b.D, b.U, b.L), std::invalid_argument);
}

}  // namespace
}  // namespace flexcrank::hb
