// Node-major solve: the real Galerkin system with each coordinate's 2H + 1
// unknowns side by side, block-tridiagonal in the groups of coordinates
// (harmonic_balance.h), factored by BlockTridiagonalLU.
//
// Real form. With X_0 = c_0, X_m = (b_m - i a_m) / 2 and X_{-m} = conj(X_m),
// row k of the complex system, S_k = sum_m A_{k,m} X_m = F_k, becomes
//   S_k = A_{k,0} c_0 + sum_{m>=1} [P_{k,m} b_m + Q_{k,m} a_m],
//   P_{k,m} = (A_{k,m} + A_{k,-m}) / 2,  Q_{k,m} = i (A_{k,-m} - A_{k,m}) / 2,
// and the real equations are Re S_0 = Re F_0 (S_0 is real for a
// conjugate-symmetric X), 2 Re S_k = 2 Re F_k and -2 Im S_k = -2 Im F_k: the
// right-hand side is F's own rows (c_0, a_k, b_k).
#include <complex>
#include <cstdlib>

#include "flexcrank/hb/block_tridiagonal.h"
#include "internal.h"

namespace flexcrank::hb {

using cd = std::complex<double>;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// The (2H+1) x (2H+1) real block of coordinate pair e (rows: equations c_0,
// a_1, b_1, ...; columns: unknowns in the same order).
void fill_real_block(const HarmonicBalance::Blocks& b, Eigen::Index e, int H, Eigen::Ref<MatrixXd> out) {
  const int J = static_cast<int>(b.M.rows()) - 1;
  auto at = [&](const Eigen::MatrixXcd& s, int l) {
    const cd v = s(std::abs(l), e);
    return l >= 0 ? v : std::conj(v);
  };
  auto a = [&](int k, int m) {
    const int l = k - m;
    if (std::abs(l) > J) return cd(0);
    const double w = m * b.Omega;
    return at(b.K, l) - (w * w) * at(b.M, l) + cd(0, w) * at(b.C, l);
  };
  for (int k = 0; k <= H; ++k) {
    const cd a0 = a(k, 0);
    const int ck = 2 * k, sk = 2 * k - 1;  // rows of b_k (cos) and a_k (sin)
    if (k == 0) {
      out(0, 0) = a0.real();
    } else {
      out(ck, 0) = 2 * a0.real();
      out(sk, 0) = -2 * a0.imag();
    }
    for (int m = std::max(1, k - J); m <= H; ++m) {
      if (m - k > J && m + k > J) break;  // both A_{k,m} and A_{k,-m} out of band from here on
      const cd ap = a(k, m), an = a(k, -m);
      const cd P = 0.5 * (ap + an);
      const double reQ = 0.5 * (ap.imag() - an.imag()), imQ = 0.5 * (an.real() - ap.real());
      if (k == 0) {
        out(0, 2 * m) = P.real();
        out(0, 2 * m - 1) = reQ;
      } else {
        out(ck, 2 * m) = 2 * P.real();
        out(sk, 2 * m) = -2 * P.imag();
        out(ck, 2 * m - 1) = 2 * reQ;
        out(sk, 2 * m - 1) = -2 * imQ;
      }
    }
  }
}

}  // namespace

HbResult HarmonicBalance::solve_node_major(const Blocks& b, MatrixXd& rows) const {
  const int R = 2 * H_ + 1;
  const size_t G = group_start_.size() - 1;
  std::vector<int> sizes(G);
  for (size_t g = 0; g < G; ++g) sizes[g] = R * (group_start_[g + 1] - group_start_[g]);
  // entries_ is row-major: the entries of rows group_start_[g] .. lie
  // between first[g] and first[g + 1].
  std::vector<size_t> first(G + 1, entries_.size());
  for (size_t g = 0, e = 0; g < G; ++g) {
    while (e < entries_.size() && entries_[e][0] < group_start_[g]) ++e;
    first[g] = e;
  }
  auto fill = [&](int g, Eigen::Ref<MatrixXd> left, Eigen::Ref<MatrixXd> diagonal, Eigen::Ref<MatrixXd> right) {
    const size_t u = static_cast<size_t>(g);
    for (size_t e = first[u]; e < first[u + 1]; ++e) {
      const int i = entries_[e][0], j = entries_[e][1];
      // Columns lie in groups g - 1 .. g + 1 (find_pattern).
      const size_t gj = j < group_start_[u] ? u - 1 : j < group_start_[u + 1] ? u : u + 1;
      Eigen::Ref<MatrixXd>& target = gj < u ? left : gj == u ? diagonal : right;
      fill_real_block(b, static_cast<Eigen::Index>(e), H_,
                      target.block(R * (i - group_start_[u]), R * (j - group_start_[gj]), R, R));
    }
  };
  // Per-thread storage, reused by the next solve of the same size (a sweep):
  // a fresh allocation per point cost as much as the factorisation in page
  // faults (bench_hb, n = 64).
  thread_local BlockTridiagonalLU lu;
  lu.factor(sizes, fill);
  HbResult result;
  result.method = "node-major";
  result.rcond = singularity_indicator(lu.pivot_ratio(), [&] { return lu.rcond_estimate(); });
  if (!(result.rcond >= kSingularRcond)) {
    result.status = HbStatus::singular;
    return result;
  }
  rows.resize(R, N_);  // column i: coordinate i's unknowns, the node-major right-hand side
  for (int i = 0; i < N_; ++i) {
    rows(0, i) = b.F[0](i).real();
    for (int k = 1; k <= H_; ++k) {
      rows(2 * k, i) = 2 * b.F[static_cast<size_t>(k)](i).real();
      rows(2 * k - 1, i) = -2 * b.F[static_cast<size_t>(k)](i).imag();
    }
  }
  Eigen::Map<Eigen::VectorXd> f(rows.data(), rows.size());
  lu.solve(f);
  return result;
}

}  // namespace flexcrank::hb
