// Harmonic-major solves: block elimination over the harmonics, the
// preconditioned iteration for `exact` kinematics, and the dense LU that
// backs both (harmonic_balance.h).
#include <cmath>
#include <complex>
#include <limits>

#include <Eigen/LU>

#include "internal.h"

namespace flexcrank::hb {

using cd = std::complex<double>;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;

namespace {

// The coefficient harmonics as dense N x N matrices, and the Galerkin blocks.
struct DenseBlocks {
  double Omega = 0;
  int J = 0;
  std::vector<MatrixXcd> M, C, K;  // harmonics j = 0..J
  const std::vector<VectorXcd>* F = nullptr;

  // Scatters b's sparse harmonics, reusing the storage of a previous call.
  void assign(const HarmonicBalance::Blocks& b, const std::vector<std::array<int, 2>>& entries, int N) {
    Omega = b.Omega;
    J = static_cast<int>(b.M.rows()) - 1;
    F = &b.F;
    const Eigen::MatrixXcd* sparse[3] = {&b.M, &b.C, &b.K};
    std::vector<MatrixXcd>* dense[3] = {&M, &C, &K};
    for (int g = 0; g < 3; ++g) {
      dense[g]->resize(static_cast<size_t>(J) + 1);
      for (int j = 0; j <= J; ++j) {
        MatrixXcd& d = (*dense[g])[static_cast<size_t>(j)];
        d.setZero(N, N);
        for (size_t e = 0; e < entries.size(); ++e) {
          d(entries[e][0], entries[e][1]) = (*sparse[g])(j, static_cast<Eigen::Index>(e));
        }
      }
    }
  }
  // Galerkin block A_{k,m}, written into out (no temporaries).
  void A(int k, int m, MatrixXcd& out) const {
    const int j = k - m;
    const double w = m * Omega;
    const size_t u = static_cast<size_t>(std::abs(j));
    if (std::abs(j) > J) {
      out.setZero();
    } else if (j >= 0) {
      out.noalias() = K[u] - (w * w) * M[u] + cd(0, w) * C[u];
    } else {
      out.noalias() = K[u].conjugate() - (w * w) * M[u].conjugate() + cd(0, w) * C[u].conjugate();
    }
  }
};

// singularity_indicator (internal.h) of an Eigen LU.
template <class LU>
double lu_singularity(const LU& lu) {
  const auto d = lu.matrixLU().diagonal().cwiseAbs();
  const double hi = d.maxCoeff(), lo = d.minCoeff();
  return singularity_indicator(std::isfinite(lo) && hi > 0 ? lo / hi : 0.0, [&] { return lu.rcond(); });
}

// LU with partial pivoting of the small complex blocks S_k (N = 3n or 3n - 1
// dofs: 12 on the default rod), in plain loops. At these sizes Eigen's
// blocked LU, its triangular solves and its pivot search (|z| by hypot) cost
// more in overhead than in arithmetic; the pivot here is the largest
// |Re| + |Im| (LAPACK's cabs1), which bounds growth the same way. The
// reciprocal condition estimate, needed only when the pivot ratio is below
// the gate, comes from Eigen's LU of the kept original.
class SmallComplexLU {
 public:
  void compute(const MatrixXcd& A) {
    original_ = A;
    lu_ = A;
    const Eigen::Index n = A.rows();
    perm_.resize(n);
    inverse_diagonal_.resize(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::Index p = k;
      double best = -1;
      for (Eigen::Index i = k; i < n; ++i) {
        const double a = std::abs(lu_(i, k).real()) + std::abs(lu_(i, k).imag());
        if (a > best) {
          best = a;
          p = i;
        }
      }
      perm_(k) = static_cast<int>(p);
      if (p != k) lu_.row(k).swap(lu_.row(p));
      const cd pivot = lu_(k, k);
      const double size = std::norm(pivot);  // 1 / p = conj(p) / |p|^2 (no library division)
      inverse_diagonal_(k) = size > 0 ? std::conj(pivot) / size : cd(0);  // singular: the pivot ratio says so
      for (Eigen::Index i = k + 1; i < n; ++i) lu_(i, k) = times(lu_(i, k), inverse_diagonal_(k));
      for (Eigen::Index j = k + 1; j < n; ++j) axpy(n - k - 1, -lu_(k, j), &lu_(k + 1, k), &lu_(k + 1, j));
    }
  }

  // B <- A^{-1} B, in place, for any number of columns.
  template <class Matrix>
  void solve_in_place(Matrix& B) const {
    const Eigen::Index n = lu_.rows();
    for (Eigen::Index k = 0; k < n; ++k) {
      if (perm_(k) != k) B.row(k).swap(B.row(perm_(k)));
    }
    for (Eigen::Index c = 0; c < B.cols(); ++c) {
      cd* x = &B(0, c);
      for (Eigen::Index k = 0; k < n; ++k) axpy(n - k - 1, -x[k], &lu_(k + 1, k), x + k + 1);  // unit lower
      for (Eigen::Index k = n - 1; k >= 0; --k) {                                              // upper
        x[k] = times(x[k], inverse_diagonal_(k));
        axpy(k, -x[k], &lu_(0, k), x);
      }
    }
  }

  double singularity() const {
    const auto d = lu_.diagonal().cwiseAbs2();  // the ratio of |u_kk| from their squares: one root
    const double hi = d.maxCoeff(), lo = d.minCoeff();
    return singularity_indicator(std::isfinite(lo) && hi > 0 ? std::sqrt(lo / hi) : 0.0,
                                 [&] { return Eigen::PartialPivLU<MatrixXcd>(original_).rcond(); });
  }

 private:
  // Complex products written out: the library's operator* checks for
  // infinities on every product, which here only costs (a non-finite
  // entry propagates as NaN, and the caller checks the answer).
  static cd times(cd a, cd b) {
    return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
  }
  // y += a x over m entries.
  static void axpy(Eigen::Index m, cd a, const cd* x, cd* y) {
    if (a == cd(0)) return;
    const double ar = a.real(), ai = a.imag();
    for (Eigen::Index i = 0; i < m; ++i) {
      const double xr = x[i].real(), xi = x[i].imag();
      y[i] = cd(y[i].real() + ar * xr - ai * xi, y[i].imag() + ar * xi + ai * xr);
    }
  }

  MatrixXcd original_, lu_;
  VectorXcd inverse_diagonal_;
  Eigen::VectorXi perm_;
};

// Block elimination of the block-tridiagonal part of the system (see header).
struct TridiagonalFactor {
  int H = 0;
  std::vector<SmallComplexLU> S;  // S_k, k = 1..H
  std::vector<MatrixXcd> Z;       // S_k^{-1} L_k, k = 1..H
  std::vector<MatrixXcd> U;       // U_k = A_{k,k+1}, k = 0..H-1
  Eigen::PartialPivLU<MatrixXd> R0;
  double rcond = 1;          // smallest singularity indicator over the factorisations
  std::vector<VectorXcd> y;  // scratch of solve()
  VectorXcd g;

  MatrixXcd Sk, Lk;  // scratch of factor()

  // Reuses the storage of a previous factorisation of the same size.
  void factor(const DenseBlocks& b, int harmonics) {
    H = harmonics;
    rcond = 1;
    const Eigen::Index N = b.M[0].rows();
    S.resize(static_cast<size_t>(H) + 1);
    Z.resize(static_cast<size_t>(H) + 1);
    U.resize(static_cast<size_t>(H));
    for (int k = 0; k < H; ++k) {
      U[static_cast<size_t>(k)].resize(N, N);
      b.A(k, k + 1, U[static_cast<size_t>(k)]);
    }
    Sk.resize(N, N);
    Lk.resize(N, N);
    b.A(H, H, Sk);
    for (int k = H; k >= 1; --k) {
      const size_t u = static_cast<size_t>(k);
      S[u].compute(Sk);
      rcond = std::min(rcond, S[u].singularity());
      Z[u].resize(N, N);
      b.A(k, k - 1, Z[u]);
      S[u].solve_in_place(Z[u]);
      if (k > 1) {
        b.A(k - 1, k - 1, Sk);
        Sk.noalias() -= U[u - 1].lazyProduct(Z[u]);
      }
    }
    // Row 0 is real: D_0 X_0 + 2 Re(U_0 X_1) = F_0 with X_1 = y_1 - Z_1 X_0.
    b.A(0, 0, Sk);
    Lk.noalias() = U[0] * Z[1];
    const MatrixXd R = Sk.real() - 2.0 * Lk.real();
    R0.compute(R);
    rcond = std::min(rcond, lu_singularity(R0));
  }

  void solve(const std::vector<VectorXcd>& F, std::vector<VectorXcd>& X) {
    y.resize(static_cast<size_t>(H) + 1);
    g = F[static_cast<size_t>(H)];
    for (int k = H; k >= 1; --k) {
      const size_t u = static_cast<size_t>(k);
      y[u] = g;
      S[u].solve_in_place(y[u]);
      if (k > 1) {
        g = F[u - 1];
        g.noalias() -= U[u - 1] * y[u];
      }
    }
    const VectorXd h0 = F[0].real() - 2.0 * (U[0] * y[1]).real();
    X.resize(static_cast<size_t>(H) + 1);
    X[0] = R0.solve(h0).cast<cd>();
    for (int k = 1; k <= H; ++k) {
      const size_t u = static_cast<size_t>(k);
      X[u] = y[u];
      X[u].noalias() -= Z[u] * X[u - 1];
    }
  }
};

double norm(const std::vector<VectorXcd>& X) {
  double s = 0;
  for (const VectorXcd& x : X) s += x.squaredNorm();
  return std::sqrt(s);
}

// r = F - A x over all coupled harmonics |k - m| <= J.
void residual(const DenseBlocks& b, int H, const std::vector<VectorXcd>& x, std::vector<VectorXcd>& r) {
  r = *b.F;
  const Eigen::Index N = b.M[0].rows();
  VectorXcd xm(N), xM(N), xC(N);
  for (int m = -H; m <= H; ++m) {
    if (m >= 0)
      xm = x[static_cast<size_t>(m)];
    else
      xm = x[static_cast<size_t>(-m)].conjugate();
    const double w = m * b.Omega;
    xM = (-w * w) * xm;
    xC = cd(0, w) * xm;
    for (int k = std::max(0, m - b.J); k <= std::min(H, m + b.J); ++k) {
      const int j = k - m;
      VectorXcd& rk = r[static_cast<size_t>(k)];
      const size_t u = static_cast<size_t>(std::abs(j));
      if (j >= 0) {
        rk.noalias() -= b.K[u] * xm;
        rk.noalias() -= b.M[u] * xM;
        rk.noalias() -= b.C[u] * xC;
      } else {
        rk.noalias() -= b.K[u].conjugate() * xm;
        rk.noalias() -= b.M[u].conjugate() * xM;
        rk.noalias() -= b.C[u].conjugate() * xC;
      }
    }
  }
}

// The stationary iteration preconditioned by P (header). False when it does
// not contract: the dense LU decides.
bool iterate(const DenseBlocks& b, int H, TridiagonalFactor& P, std::vector<VectorXcd>& X, HbResult& result) {
  std::vector<VectorXcd> r, d;
  double previous = INFINITY;
  constexpr double kTolerance = 1e-14;
  const double rounding_level = std::max(1e-12, 10 * std::numeric_limits<double>::epsilon() / P.rcond);
  constexpr int kMaxSweeps = 200;
  for (int it = 1;; ++it) {
    residual(b, H, X, r);
    P.solve(r, d);
    for (int k = 0; k <= H; ++k) X[static_cast<size_t>(k)] += d[static_cast<size_t>(k)];
    const double upd = norm(d) / std::max(norm(X), 1e-300);
    result.iterations = it;
    result.update = upd;
    if (!(upd >= kTolerance)) return true;  // converged (or NaN: caught by the caller)
    // Stalled: at rounding level that is convergence (the update is the
    // rounding noise of the residual, ~ eps / rcond, no worse than what a
    // dense LU would deliver); well above it the iteration does not
    // contract (near a resonance, or lambda near 1).
    const bool stalled = it >= 3 && upd > 0.9 * previous;
    if (stalled && upd < rounding_level) return true;
    if (it >= kMaxSweeps || stalled) return false;
    previous = upd;
  }
}

// Whole Galerkin system over k, m = -H..H (its solution is
// conjugate-symmetric), by LU with partial pivoting.
void solve_dense(const DenseBlocks& b, int H, std::vector<VectorXcd>& X, HbResult& result) {
  const Eigen::Index N = b.M[0].rows();
  const Eigen::Index n = (2 * H + 1) * N;
  MatrixXcd A(n, n), block(N, N);
  VectorXcd F(n);
  for (int k = -H; k <= H; ++k) {
    const Eigen::Index row = (k + H) * N;
    const VectorXcd& f = (*b.F)[static_cast<size_t>(std::abs(k))];
    F.segment(row, N) = k >= 0 ? f : VectorXcd(f.conjugate());
    for (int m = -H; m <= H; ++m) {
      b.A(k, m, block);
      A.block(row, (m + H) * N, N, N) = block;
    }
  }
  Eigen::PartialPivLU<MatrixXcd> lu(A);
  result.method = "dense-lu";
  result.rcond = lu.rcond();
  if (!(result.rcond >= HarmonicBalance::kSingularRcond)) {
    result.status = HbStatus::singular;
    return;
  }
  const VectorXcd Xall = lu.solve(F);
  X.resize(static_cast<size_t>(H) + 1);
  for (int k = 0; k <= H; ++k) X[static_cast<size_t>(k)] = Xall.segment((k + H) * N, N);
  X[0] = X[0].real().cast<cd>();
}

}  // namespace

HbResult HarmonicBalance::solve_harmonic_major(const Blocks& blocks, std::vector<VectorXcd>& X) const {
  // Per-thread storage, reused by the next solve of the same size (a sweep):
  // no allocation per point.
  thread_local DenseBlocks b;
  thread_local TridiagonalFactor P;
  b.assign(blocks, entries_, N_);
  HbResult result;
  // Block-tridiagonal part: the whole system for `linear`, the
  // preconditioner for `exact`.
  P.factor(b, H_);
  result.rcond = P.rcond;
  if (P.rcond < kSingularRcond) {
    solve_dense(b, H_, X, result);
    return result;
  }
  P.solve(blocks.F, X);
  if (k_ == mechanism::Kinematics::linear) {
    result.method = "harmonic-major";
    return result;
  }
  result.method = "harmonic-major-iteration";
  if (!iterate(b, H_, P, X, result)) solve_dense(b, H_, X, result);
  return result;
}

}  // namespace flexcrank::hb
