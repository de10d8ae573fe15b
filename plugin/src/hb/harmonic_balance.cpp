#include "flexcrank/hb/harmonic_balance.h"

#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/LU>

#include "flexcrank/hb/fourier.h"

namespace flexcrank::hb {

using cd = std::complex<double>;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;
using mechanism::Kinematics;

double coefficient_decay_rate(double lambda) {
  return lambda / (1.0 + std::sqrt(1.0 - lambda * lambda));
}

int alias_free_samples(double lambda, int J, int minimum) {
  const double rho = coefficient_decay_rate(lambda);
  const int margin = static_cast<int>(std::ceil(std::log(1e-17) / std::log(rho))) + 1;
  return next_power_of_two(std::max({minimum, 2 * J + 2, J + margin}));
}

int default_harmonics(double lambda, double tolerance) {
  const double rho = coefficient_decay_rate(lambda);
  if (!(rho > 0 && rho < 1) || !(tolerance > 0 && tolerance < 1)) return 64;
  const int H = static_cast<int>(std::ceil(std::log(tolerance) / std::log(rho))) - 1;
  return std::min(64, std::max(2, H));
}

double estimate_memory_bytes(int N, int H, Kinematics k) {
  const double n2 = double(N) * N, c = 16.0;  // bytes per complex
  const double J1 = k == Kinematics::linear ? 2.0 : 2.0 * H + 1;
  const double coefficients = 9 * J1 * n2 * c;  // 3 groups x 3 powers
  const double per_omega = 3 * J1 * n2 * c;
  const double elimination = 3 * (H + 1.0) * n2 * c;
  const double dense = std::pow((2.0 * H + 1) * N, 2) * c;
  return coefficients + per_omega + elimination + dense;
}

double estimate_cpu_seconds(int N, int H, Kinematics k, bool floquet) {
  const double n3 = std::max(1.0, std::pow(N / 12.0, 3));
  const double hb = (k == Kinematics::linear ? 64e-6 : 513e-6) * n3 * std::max(1, H) / 8.0;
  return 2 * (hb + (floquet ? 2.3e-3 * n3 : 0.0));
}

const char* to_string(HbStatus s) {
  switch (s) {
    case HbStatus::ok:
      return "ok";
    case HbStatus::singular:
      return "singular";
    case HbStatus::non_finite:
      return "non-finite";
  }
  return "?";
}

struct HarmonicBalance::Blocks {
  double Omega = 0;
  std::vector<MatrixXcd> M, C, K;  // harmonics j = 0..J of M(t), C(t), K(t)
  std::vector<VectorXcd> F;        // harmonics k = 0..H of F(t)

  // Harmonic j (any sign) of a coefficient series.
  static MatrixXcd at(const std::vector<MatrixXcd>& c, int j) {
    return j >= 0 ? c[static_cast<size_t>(j)] : MatrixXcd(c[static_cast<size_t>(-j)].conjugate());
  }
  // Galerkin block A_{k,m}, written into out (no temporaries).
  void A(int k, int m, MatrixXcd& out) const {
    const int j = k - m;
    const double w = m * Omega;
    const size_t u = static_cast<size_t>(std::abs(j));
    if (j >= 0) {
      out.noalias() = K[u] - (w * w) * M[u] + cd(0, w) * C[u];
    } else {
      out.noalias() = K[u].conjugate() - (w * w) * M[u].conjugate() + cd(0, w) * C[u].conjugate();
    }
  }
  MatrixXcd A(int k, int m) const {
    MatrixXcd out(M[0].rows(), M[0].cols());
    A(k, m, out);
    return out;
  }
};

HarmonicBalance::HarmonicBalance(const mechanism::PeriodicModel& model, Kinematics k, int harmonics)
    : model_(model), k_(k), H_(harmonics), J_(0), N_(model.size()), samples_(0) {
  if (harmonics < 1 || harmonics > 64) {
    throw std::invalid_argument("harmonic balance: harmonics must be in 1..64, got " + std::to_string(harmonics));
  }
  // Coefficient harmonics needed: |k - m| <= 2H (exact); 1 (linear: the
  // first-order coefficients are c + d cos(theta) + e sin(theta)).
  J_ = k == Kinematics::linear ? 1 : 2 * H_;
  samples_ = alias_free_samples(model.kinematics().lambda(), J_, 16);

  // Sample every scalar coefficient once and transform it.
  std::vector<mechanism::KinematicScalars> s(static_cast<size_t>(samples_));
  for (int i = 0; i < samples_; ++i) {
    s[static_cast<size_t>(i)] = model.scalars(2.0 * M_PI * i / samples_, k);
  }
  auto harmonics_of = [&](const mechanism::Coefficient& c) {
    std::vector<double> v(static_cast<size_t>(samples_));
    for (int i = 0; i < samples_; ++i) v[static_cast<size_t>(i)] = c.value(s[static_cast<size_t>(i)], k);
    return real_harmonics(v, J_);
  };
  const std::vector<mechanism::MatrixTerm>* groups[3] = {&model.mass_terms(), &model.damping_terms(),
                                                         &model.stiffness_terms()};
  for (int g = 0; g < 3; ++g) {
    for (const mechanism::MatrixTerm& term : *groups[g]) {
      std::vector<MatrixXcd>& dst = coef_[g][static_cast<size_t>(term.c.omega_power)];
      if (dst.empty()) dst.assign(static_cast<size_t>(J_) + 1, MatrixXcd::Zero(N_, N_));
      const std::vector<cd> h = harmonics_of(term.c);
      for (int j = 0; j <= J_; ++j) {
        if (h[static_cast<size_t>(j)] != 0.0)
          dst[static_cast<size_t>(j)] += h[static_cast<size_t>(j)] * term.B.cast<cd>();
      }
    }
  }
  force_.assign(static_cast<size_t>(H_) + 1, VectorXcd::Zero(N_));
  for (const mechanism::VectorTerm& term : model.force_terms()) {
    if (term.c.omega_power != 2) throw std::logic_error("harmonic balance: force not ~ Omega^2");
    const std::vector<cd> h = harmonics_of(term.c);
    for (int j = 0; j <= std::min(H_, J_); ++j)
      force_[static_cast<size_t>(j)] += h[static_cast<size_t>(j)] * term.b.cast<cd>();
  }
}

HarmonicBalance::Blocks HarmonicBalance::combine(double Omega) const {
  Blocks b;
  b.Omega = Omega;
  const double pw[3] = {1.0, Omega, Omega * Omega};
  std::vector<MatrixXcd>* out[3] = {&b.M, &b.C, &b.K};
  for (int g = 0; g < 3; ++g) {
    out[g]->assign(static_cast<size_t>(J_) + 1, MatrixXcd::Zero(N_, N_));
    for (int p = 0; p < 3; ++p) {
      const std::vector<MatrixXcd>& c = coef_[g][static_cast<size_t>(p)];
      if (c.empty()) continue;
      for (int j = 0; j <= J_; ++j) (*out[g])[static_cast<size_t>(j)] += pw[p] * c[static_cast<size_t>(j)];
    }
  }
  b.F.resize(static_cast<size_t>(H_) + 1);
  for (int k = 0; k <= H_; ++k) b.F[static_cast<size_t>(k)] = pw[2] * force_[static_cast<size_t>(k)];
  return b;
}

using HarmonicBalance_Blocks = HarmonicBalance::Blocks;

namespace {

// Singularity indicator of an LU factorisation. The smallest over largest
// pivot magnitude is free but overestimates the reciprocal condition number
// (it read 1e-12 at an exact resonance); Eigen's rcond() estimate costs
// several extra solves. So the estimate is computed only for factorisations
// whose pivot ratio is below kRcondGate (at an exact resonance the ratio
// read 1e-12 with a true 1e-16: the gate keeps 4 orders above the 1e-13
// singularity threshold).
constexpr double kRcondGate = 1e-9;
template <class LU>
double singularity_indicator(const LU& lu) {
  const auto d = lu.matrixLU().diagonal().cwiseAbs();
  const double hi = d.maxCoeff(), lo = d.minCoeff();
  const double ratio = std::isfinite(lo) && hi > 0 ? lo / hi : 0.0;
  if (ratio >= kRcondGate) return ratio;
  const double r = lu.rcond();
  return std::isfinite(r) ? r : 0.0;
}

// Block elimination of the block-tridiagonal part of the system (see header).
struct TridiagonalFactor {
  int H = 0;
  std::vector<Eigen::PartialPivLU<MatrixXcd>> S;  // S_k, k = 1..H
  std::vector<MatrixXcd> Z;                       // S_k^{-1} L_k, k = 1..H
  std::vector<MatrixXcd> U;                       // U_k = A_{k,k+1}, k = 0..H-1
  Eigen::PartialPivLU<MatrixXd> R0;
  double rcond = 1;          // smallest singularity indicator over the factorisations
  std::vector<VectorXcd> y;  // scratch of solve()
  VectorXcd g;

  void factor(const HarmonicBalance_Blocks& b, int harmonics) {
    H = harmonics;
    const Eigen::Index N = b.M[0].rows();
    S.resize(static_cast<size_t>(H) + 1);
    Z.assign(static_cast<size_t>(H) + 1, MatrixXcd(N, N));
    U.assign(static_cast<size_t>(H), MatrixXcd(N, N));
    for (int k = 0; k < H; ++k) b.A(k, k + 1, U[static_cast<size_t>(k)]);
    MatrixXcd Sk(N, N), Lk(N, N);
    b.A(H, H, Sk);
    for (int k = H; k >= 1; --k) {
      const size_t u = static_cast<size_t>(k);
      S[u].compute(Sk);
      rcond = std::min(rcond, singularity_indicator(S[u]));
      b.A(k, k - 1, Lk);
      Z[u].noalias() = S[u].solve(Lk);
      if (k > 1) {
        b.A(k - 1, k - 1, Sk);
        Sk.noalias() -= U[u - 1] * Z[u];
      }
    }
    // Row 0 is real: D_0 X_0 + 2 Re(U_0 X_1) = F_0 with X_1 = y_1 - Z_1 X_0.
    b.A(0, 0, Sk);
    Lk.noalias() = U[0] * Z[1];
    const MatrixXd R = Sk.real() - 2.0 * Lk.real();
    R0.compute(R);
    rcond = std::min(rcond, singularity_indicator(R0));
  }

  void solve(const std::vector<VectorXcd>& F, std::vector<VectorXcd>& X) {
    y.resize(static_cast<size_t>(H) + 1);
    g = F[static_cast<size_t>(H)];
    for (int k = H; k >= 1; --k) {
      const size_t u = static_cast<size_t>(k);
      y[u] = S[u].solve(g);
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

}  // namespace

// To be split with the node-major solver (docs/architecture.md).
HbResult HarmonicBalance::solve(double Omega) const {  // NOLINT(readability-function-size)
  if (!(std::isfinite(Omega) && Omega > 0)) {
    std::ostringstream os;
    os.precision(17);
    os << "harmonic balance: Omega must be finite and > 0, got " << Omega;
    throw std::invalid_argument(os.str());
  }
  const Blocks b = combine(Omega);
  const int H = H_, N = N_;
  HbResult result;
  std::vector<VectorXcd> X;

  // Block-tridiagonal part: the whole system for `linear`, the
  // preconditioner for `exact`.
  TridiagonalFactor P;
  P.factor(b, H);
  result.rcond = P.rcond;
  bool need_dense = P.rcond < kSingularRcond;
  if (!need_dense) {
    P.solve(b.F, X);
    if (k_ == Kinematics::linear) {
      result.method = "block-tridiagonal";
    } else {
      result.method = "preconditioned-iteration";
      // r = F - A x over all coupled harmonics |k - m| <= J.
      auto apply = [&](const std::vector<VectorXcd>& x, std::vector<VectorXcd>& r) {
        r = b.F;
        VectorXcd xm(N), xM(N), xC(N);
        for (int m = -H; m <= H; ++m) {
          if (m >= 0)
            xm = x[static_cast<size_t>(m)];
          else
            xm = x[static_cast<size_t>(-m)].conjugate();
          const double w = m * Omega;
          xM = (-w * w) * xm;
          xC = cd(0, w) * xm;
          for (int k = std::max(0, m - J_); k <= std::min(H, m + J_); ++k) {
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
      };
      std::vector<VectorXcd> r, d;
      double previous = INFINITY;
      constexpr double kTolerance = 1e-14;
      const double rounding_level = std::max(1e-12, 10 * std::numeric_limits<double>::epsilon() / P.rcond);
      constexpr int kMaxSweeps = 200;
      for (int it = 1;; ++it) {
        apply(X, r);
        P.solve(r, d);
        for (int k = 0; k <= H; ++k) X[static_cast<size_t>(k)] += d[static_cast<size_t>(k)];
        const double upd = norm(d) / std::max(norm(X), 1e-300);
        result.iterations = it;
        result.update = upd;
        if (!(upd >= kTolerance)) break;  // converged (or NaN: caught below)
        // Stalled: at rounding level that is convergence (the update is the
        // rounding noise of the residual, ~ eps / rcond, no worse than what a
        // dense LU would deliver); well above it the iteration does not
        // contract (near a resonance, or lambda near 1): the dense LU decides.
        const bool stalled = it >= 3 && upd > 0.9 * previous;
        if (stalled && upd < rounding_level) break;
        if (it >= kMaxSweeps || stalled) {
          need_dense = true;
          break;
        }
        previous = upd;
      }
    }
  }

  if (need_dense) {
    // Whole Galerkin system over k, m = -H..H (its solution is
    // conjugate-symmetric), by LU with partial pivoting.
    const int n = (2 * H + 1) * N;
    MatrixXcd A(n, n);
    VectorXcd F(n);
    for (int k = -H; k <= H; ++k) {
      const int row = (k + H) * N;
      F.segment(row, N) = k >= 0 ? b.F[static_cast<size_t>(k)] : VectorXcd(b.F[static_cast<size_t>(-k)].conjugate());
      for (int m = -H; m <= H; ++m) {
        if (std::abs(k - m) > J_) {
          A.block(row, (m + H) * N, N, N).setZero();
        } else {
          A.block(row, (m + H) * N, N, N) = b.A(k, m);
        }
      }
    }
    Eigen::PartialPivLU<MatrixXcd> lu(A);
    result.method = "dense-lu";
    result.rcond = lu.rcond();
    if (!(result.rcond >= kSingularRcond)) {
      result.status = HbStatus::singular;
      return result;
    }
    const VectorXcd Xall = lu.solve(F);
    X.resize(static_cast<size_t>(H) + 1);
    for (int k = 0; k <= H; ++k) X[static_cast<size_t>(k)] = Xall.segment((k + H) * N, N);
    X[0] = X[0].real().cast<cd>();
  }

  PeriodicSolution& s = result.solution;
  s.harmonics = H;
  s.names = model_.dofs().names;
  s.coefficients.resize(2 * H + 1, N);
  s.coefficients.row(0) = X[0].real().transpose();
  for (int k = 1; k <= H; ++k) {
    s.coefficients.row(2 * k - 1) = -2.0 * X[static_cast<size_t>(k)].imag().transpose();
    s.coefficients.row(2 * k) = 2.0 * X[static_cast<size_t>(k)].real().transpose();
  }
  if (model_.reduced()) s.coefficients = model_.to_dofs(s.coefficients);  // reduced coordinates -> dofs x
  if (!s.coefficients.allFinite()) result.status = HbStatus::non_finite;
  return result;
}

}  // namespace flexcrank::hb
