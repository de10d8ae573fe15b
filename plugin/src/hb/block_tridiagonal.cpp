#include "flexcrank/hb/block_tridiagonal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

namespace flexcrank::hb {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// Columns factored between two trailing updates: the updates are matrix
// products of this inner size.
constexpr int kPanelColumns = 32;

void check_block(const MatrixXd& m, Eigen::Index rows, Eigen::Index cols, const char* what, size_t g) {
  if (m.rows() != rows || m.cols() != cols) {
    throw std::invalid_argument(std::string("block-tridiagonal LU: block ") + what + "[" + std::to_string(g) + "] is " +
                                std::to_string(m.rows()) + " x " + std::to_string(m.cols()) + ", expected " +
                                std::to_string(rows) + " x " + std::to_string(cols));
  }
}

// Row of the largest modulus in column c over rows [from, to), or -1.
Eigen::Index largest(const MatrixXd& W, Eigen::Index c, Eigen::Index from, Eigen::Index to) {
  if (to <= from) return -1;
  Eigen::Index i = 0;
  W.col(c).segment(from, to - from).cwiseAbs().maxCoeff(&i);
  return from + i;
}

}  // namespace

void BlockTridiagonalLU::factor(const std::vector<MatrixXd>& D, const std::vector<MatrixXd>& U,
                                const std::vector<MatrixXd>& L) {
  const size_t G = D.size();
  if (G == 0 || U.size() + 1 != G || L.size() + 1 != G) {
    throw std::invalid_argument("block-tridiagonal LU: needs G >= 1 diagonal and G - 1 off-diagonal blocks");
  }
  std::vector<int> sizes(G);
  for (size_t g = 0; g < G; ++g) sizes[g] = static_cast<int>(D[g].rows());
  for (size_t g = 0; g < G; ++g) {
    check_block(D[g], sizes[g], sizes[g], "D", g);
    if (g + 1 < G) {
      check_block(U[g], sizes[g], sizes[g + 1], "U", g);
      check_block(L[g], sizes[g + 1], sizes[g], "L", g);
    }
  }
  factor(sizes, [&](int g, Eigen::Ref<MatrixXd> left, Eigen::Ref<MatrixXd> diagonal, Eigen::Ref<MatrixXd> right) {
    const size_t u = static_cast<size_t>(g);
    if (g > 0) left = L[u - 1];
    diagonal = D[u];
    if (u + 1 < G) right = U[u];
  });
}

void BlockTridiagonalLU::factor(const std::vector<int>& sizes, const RowFiller& fill) {
  const size_t G = sizes.size();
  if (G == 0) throw std::invalid_argument("block-tridiagonal LU: needs at least one block");
  size_ = sizes;
  offset_.assign(G + 1, 0);
  for (size_t g = 0; g < G; ++g) {
    if (sizes[g] < 1) throw std::invalid_argument("block-tridiagonal LU: block " + std::to_string(g) + " is empty");
    offset_[g + 1] = offset_[g] + sizes[g];
  }
  n_ = offset_[G];
  column_sum_.setZero(n_);
  steps_.resize(G);
  filled_ = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  auto next = [&](size_t g) { return g + 1 < G ? size_[g + 1] : 0; };
  // Block row 0, columns 0 and 1.
  carry_.setZero(size_[0], size_[0] + next(0));
  fill(0, carry_.leftCols(0), carry_.leftCols(size_[0]), carry_.rightCols(next(0)));
  column_sum_.head(carry_.cols()) += carry_.cwiseAbs().colwise().sum().transpose();
  for (size_t g = 0; g < G; ++g) {
    const int bg = size_[g], below = next(g), right2 = g + 1 < G ? next(g + 1) : 0;
    // Window: block rows g (as eliminated so far) and g+1, columns g .. g+2.
    W_.resize(bg + below, bg + below + right2);
    W_.topLeftCorner(bg, bg + below) = carry_;
    W_.topRightCorner(bg, right2).setZero();
    if (below > 0) {
      auto rows = W_.bottomRows(below);
      rows.setZero();
      fill(static_cast<int>(g) + 1, rows.leftCols(bg), rows.middleCols(bg, below), rows.rightCols(right2));
      column_sum_.segment(offset_[g], W_.cols()) += rows.cwiseAbs().colwise().sum().transpose();
    }
    Step& s = steps_[g];
    bool filled = false;
    eliminate(bg, below, s, filled);
    filled_ += filled ? 1 : 0;
    s.top = W_.topLeftCorner(bg, bg + s.width);
    s.L21 = W_.bottomLeftCorner(below, bg);
    carry_ = W_.bottomRightCorner(below, below + right2);
    const auto d = s.top.leftCols(bg).diagonal().cwiseAbs();
    lo = std::min(lo, d.minCoeff());
    hi = std::max(hi, d.maxCoeff());
  }
  norm1_ = column_sum_.maxCoeff();
  pivot_ratio_ = std::isfinite(lo) && std::isfinite(hi) && hi > 0 ? lo / hi : 0.0;
}

// Blocked right-looking LU of W's first bg columns (rows: bg of this block
// row, then `below` of the next), updating W's other columns; columns past
// bg + below (block column g+2) only once a row from below is a pivot.
void BlockTridiagonalLU::eliminate(int bg, int below, Step& s, bool& filled) {
  MatrixXd& W = W_;
  const Eigen::Index m = W.rows(), nc = W.cols(), no_fill = bg + below;
  s.pivot.assign(static_cast<size_t>(bg), 0);
  for (int c0 = 0; c0 < bg; c0 += kPanelColumns) {
    const int nb = std::min(kPanelColumns, bg - c0), c1 = c0 + nb;
    for (int c = c0; c < c1; ++c) {
      Eigen::Index p = largest(W, c, c, bg);
      const Eigen::Index q = largest(W, c, bg, m);
      if (q >= 0 && kPivotThreshold * std::abs(W(q, c)) > std::abs(W(p, c))) p = q;
      filled = filled || p >= bg;
      s.pivot[static_cast<size_t>(c)] = static_cast<int>(p);
      if (p != c) W.row(c).swap(W.row(p));
      const double pivot = W(c, c);
      if (pivot == 0.0) continue;  // singular: reported by pivot_ratio()
      W.col(c).tail(m - c - 1) /= pivot;
      W.block(c + 1, c + 1, m - c - 1, c1 - c - 1).noalias() -=
          W.col(c).tail(m - c - 1) * W.row(c).segment(c + 1, c1 - c - 1);
    }
    const Eigen::Index width = (filled ? nc : no_fill) - c1;
    if (width <= 0) continue;
    W.block(c0, c0, nb, nb).triangularView<Eigen::UnitLower>().solveInPlace(W.block(c0, c1, nb, width));
    W.block(c1, c1, m - c1, width).noalias() -= W.block(c1, c0, m - c1, nb) * W.block(c0, c1, nb, width);
  }
  s.width = static_cast<int>((filled ? nc : no_fill) - bg);
}

void BlockTridiagonalLU::solve(Eigen::Ref<MatrixXd> b) const {
  const size_t G = steps_.size();
  for (size_t g = 0; g < G; ++g) {  // forward: b <- L_g^-1 P_g b over block rows g, g+1
    const Step& s = steps_[g];
    const int o = offset_[g], bg = size_[g], below = static_cast<int>(s.L21.rows());
    for (int c = 0; c < bg; ++c) {
      if (s.pivot[static_cast<size_t>(c)] != c) b.row(o + c).swap(b.row(o + s.pivot[static_cast<size_t>(c)]));
    }
    s.top.leftCols(bg).triangularView<Eigen::UnitLower>().solveInPlace(b.middleRows(o, bg));
    if (below > 0) b.middleRows(o + bg, below).noalias() -= s.L21 * b.middleRows(o, bg);
  }
  for (size_t g = G; g-- > 0;) {  // backward: U x = b
    const Step& s = steps_[g];
    const int o = offset_[g], bg = size_[g];
    if (s.width > 0) b.middleRows(o, bg).noalias() -= s.top.rightCols(s.width) * b.middleRows(o + bg, s.width);
    s.top.leftCols(bg).triangularView<Eigen::Upper>().solveInPlace(b.middleRows(o, bg));
  }
}

void BlockTridiagonalLU::solve_transpose(Eigen::Ref<MatrixXd> b) const {
  const size_t G = steps_.size();
  for (size_t g = 0; g < G; ++g) {  // U^T y = b, forward
    const Step& s = steps_[g];
    const int o = offset_[g], bg = size_[g];
    s.top.leftCols(bg).transpose().triangularView<Eigen::Lower>().solveInPlace(b.middleRows(o, bg));
    if (s.width > 0) {
      b.middleRows(o + bg, s.width).noalias() -= s.top.rightCols(s.width).transpose() * b.middleRows(o, bg);
    }
  }
  for (size_t g = G; g-- > 0;) {  // x = P_g^T L_g^-T y, last step first
    const Step& s = steps_[g];
    const int o = offset_[g], bg = size_[g], below = static_cast<int>(s.L21.rows());
    if (below > 0) b.middleRows(o, bg).noalias() -= s.L21.transpose() * b.middleRows(o + bg, below);
    s.top.leftCols(bg).transpose().triangularView<Eigen::UnitUpper>().solveInPlace(b.middleRows(o, bg));
    for (int c = bg; c-- > 0;) {
      if (s.pivot[static_cast<size_t>(c)] != c) b.row(o + c).swap(b.row(o + s.pivot[static_cast<size_t>(c)]));
    }
  }
}

double BlockTridiagonalLU::rcond_estimate() const {
  if (!(pivot_ratio_ > 0) || n_ == 0) return 0;
  if (!(norm1_ > 0)) return 0;
  const Eigen::Index n = n_;
  auto signs = [](const VectorXd& y) { return VectorXd(y.unaryExpr([](double v) { return v >= 0 ? 1.0 : -1.0; })); };
  VectorXd x = VectorXd::Constant(n, 1.0 / static_cast<double>(n));
  solve(x);
  double estimate = x.lpNorm<1>();
  VectorXd xi = signs(x);
  VectorXd z = xi;
  solve_transpose(z);
  Eigen::Index j = 0;
  z.cwiseAbs().maxCoeff(&j);
  for (int iteration = 0; iteration < 4 && n > 1; ++iteration) {
    x.setZero();
    x(j) = 1;
    solve(x);
    const double previous = estimate;
    estimate = x.lpNorm<1>();
    const VectorXd s = signs(x);
    if (s == xi || estimate <= previous) break;
    xi = s;
    z = xi;
    solve_transpose(z);
    const Eigen::Index last = j;
    const double zmax = z.cwiseAbs().maxCoeff(&j);
    if (std::abs(z(last)) >= zmax) break;
  }
  // Higham's alternative vector guards against the cases where the
  // iteration stalls at a poor estimate.
  for (Eigen::Index i = 0; i < n; ++i) {
    x(i) = (i % 2 ? -1.0 : 1.0) * (1.0 + static_cast<double>(i) / std::max<double>(1.0, static_cast<double>(n - 1)));
  }
  solve(x);
  estimate = std::max(estimate, 2.0 * x.lpNorm<1>() / (3.0 * static_cast<double>(n)));
  const double r = 1.0 / (norm1_ * estimate);
  return std::isfinite(r) ? r : 0.0;
}

}  // namespace flexcrank::hb
