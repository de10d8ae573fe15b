#pragma once
/// @file
/// LU factorisation of a real block-tridiagonal matrix with row pivoting
/// across neighbouring block rows: a banded LU with partial pivoting, done
/// block by block so that the work is dense matrix products.
///
/// The matrix has G block rows and columns of sizes b_0 .. b_{G-1}: diagonal
/// blocks D_g, upper blocks U_g (row g, column g+1) and lower blocks L_g (row
/// g+1, column g). Step g factors the tall panel of block column g over block
/// rows g and g+1. The pivot of each column is the largest entry of block row
/// g unless an entry of block row g+1 is more than 1 / kPivotThreshold times
/// larger (threshold partial pivoting: growth is bounded by (1 + 1 /
/// threshold) per step as with partial pivoting, and the upper factor gains
/// a block in column g+2 only where a row of block row g+1 was chosen).
/// Cost: about (2/3 + 4) b^3 per block row without such rows, (2/3 + 7) b^3
/// with; storage about 3 b^2 per block row.

#include <functional>
#include <vector>

#include <Eigen/Core>

namespace flexcrank::hb {

class BlockTridiagonalLU {
 public:
  /// Pivots of block row g's own rows are kept unless a row below is this
  /// many times larger (1 would be partial pivoting).
  static constexpr double kPivotThreshold = 0.1;

  /// Writes block row g into `left` (block (g, g-1); empty for g = 0),
  /// `diagonal` and `right` (block (g, g+1); empty for the last), which are
  /// zero on entry.
  using RowFiller = std::function<void(int g, Eigen::Ref<Eigen::MatrixXd> left, Eigen::Ref<Eigen::MatrixXd> diagonal,
                                       Eigen::Ref<Eigen::MatrixXd> right)>;

  /// Factors the matrix with block sizes `sizes` (G >= 1, each >= 1), asking
  /// for each block row once, in order, when the elimination reaches it: the
  /// whole matrix is never stored. Reusing the object for matrices of the
  /// same sizes reuses its storage (no allocation).
  /// @throws std::invalid_argument for no blocks or an empty one.
  void factor(const std::vector<int>& sizes, const RowFiller& fill);

  /// The same from stored blocks: D diagonal blocks (square, G >= 1), U[g] =
  /// block (g, g+1) and L[g] = block (g+1, g), g = 0..G-2.
  /// @throws std::invalid_argument if the sizes do not fit together.
  void factor(const std::vector<Eigen::MatrixXd>& D, const std::vector<Eigen::MatrixXd>& U,
              const std::vector<Eigen::MatrixXd>& L);

  int size() const { return n_; }
  int blocks() const { return static_cast<int>(size_.size()); }
  /// Smallest over largest modulus of the upper factor's diagonal (0 for an
  /// exactly singular or non-finite factor): free, and an overestimate of
  /// the reciprocal condition number.
  double pivot_ratio() const { return pivot_ratio_; }
  /// Number of block rows whose factor gained a block in column g+2.
  int filled_blocks() const { return filled_; }

  /// Solves A x = b in place (b: size() rows, any number of columns).
  void solve(Eigen::Ref<Eigen::MatrixXd> b) const;
  /// Solves A^T x = b in place.
  void solve_transpose(Eigen::Ref<Eigen::MatrixXd> b) const;

  /// Estimate of the reciprocal 1-norm condition number 1 / (|A|_1
  /// |A^-1|_1) by Hager's method as refined by Higham (LAPACK's xLACON):
  /// a few solves with A and A^T. 0 if the factor is singular.
  double rcond_estimate() const;

 private:
  struct Step {
    Eigen::MatrixXd top;     // b_g x (b_g + width): L11\U11, then U12 over columns g+1 (and g+2)
    Eigen::MatrixXd L21;     // b_{g+1} x b_g
    std::vector<int> pivot;  // pivot[c]: window row swapped with row c
    int width = 0;           // columns of U12: b_{g+1}, or b_{g+1} + b_{g+2} when filled
  };
  void eliminate(int bg, int below, Step& s, bool& filled);

  std::vector<int> size_, offset_;
  std::vector<Step> steps_;
  Eigen::MatrixXd W_, carry_;   // the elimination window and the next block row (reused)
  Eigen::VectorXd column_sum_;  // of |A|, for the 1-norm
  int n_ = 0, filled_ = 0;
  double pivot_ratio_ = 0, norm1_ = 0;
};

}  // namespace flexcrank::hb
