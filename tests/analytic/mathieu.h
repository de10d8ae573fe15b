#pragma once
// The damped Mathieu equation x'' + c x' + (delta + eps cos t) x = 0
// (tests/analytic), as a LinearPeriodicSystem, and its first instability
// boundary from Hill's infinite determinant.
//
// On the boundary of the first (subharmonic) tongue near delta = 1/4 a
// 4 pi-periodic solution x = sum_{k odd} (a_k cos(k t / 2) + b_k sin(k t / 2))
// exists (multiplier -1). Harmonic balance of the odd half-harmonics gives a
// real linear system D(delta) z = 0; the boundary is where det D = 0. With
// K half-harmonics the truncation error decays factorially (eps^K / K!^2),
// so K = 20 is exact to rounding for eps <= 1 (Nayfeh & Mook, Nonlinear
// Oscillations, 1979, sec. 5.2-5.4).

#include <cmath>

#include <Eigen/Dense>

#include "flexcrank/mechanism/linear_periodic_system.h"

namespace flexcrank::analytic {

class Mathieu : public mechanism::LinearPeriodicSystem {
 public:
  Mathieu(double delta, double eps, double c) : delta_(delta), eps_(eps), c_(c) {}
  int size() const override { return 1; }
  double period() const override { return 2 * M_PI; }
  void evaluate(double t, Eigen::MatrixXd& M, Eigen::MatrixXd& C, Eigen::MatrixXd& K,
                Eigen::VectorXd& F) const override {
    M.setConstant(1, 1, 1.0);
    C.setConstant(1, 1, c_);
    K.setConstant(1, 1, delta_ + eps_ * std::cos(t));
    F.setZero(1);
  }

 private:
  double delta_, eps_, c_;
};

/// det of the half-harmonic balance matrix for the 4 pi-periodic solution.
inline double mathieu_hill_determinant(double delta, double eps, double c, int K = 20) {
  // Unknowns (a_k, b_k), k = 1, 3, 5, ..., 2K-1: x = a cos(w t) + b sin(w t), w = k/2.
  // eps cos(t) cos(w t) = eps/2 [cos((w+1)t) + cos((w-1)t)], likewise for sin;
  // for k = 1: cos(-t/2) = cos(t/2), sin(-t/2) = -sin(t/2).
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(2 * K, 2 * K);
  for (int i = 0; i < K; ++i) {
    const double w = (2 * i + 1) / 2.0;
    const int a = 2 * i, b = 2 * i + 1;
    // cos(w t) row: (delta - w^2) a + c w b; sin(w t) row: (delta - w^2) b - c w a.
    D(a, a) += delta - w * w;
    D(a, b) += c * w;
    D(b, b) += delta - w * w;
    D(b, a) -= c * w;
    // Coupling from harmonic j = i +- 1 through eps cos t.
    for (int j : {i - 1, i + 1}) {
      if (j < 0 || j >= K) continue;
      D(a, 2 * j) += eps / 2;
      D(b, 2 * j + 1) += eps / 2;
    }
    if (i == 0) {  // the folded term from w - 1 = -1/2
      D(a, a) += eps / 2;
      D(b, b) -= eps / 2;
    }
  }
  return D.determinant();
}

/// delta on the upper (sign = +1) or lower (-1) boundary of the first tongue,
/// by bisection of the Hill determinant around 1/4 +- eps/2.
inline double mathieu_first_boundary(double eps, double c, int sign) {
  double lo = 0.25, hi = 0.25 + sign * eps;  // the boundary lies between
  if (lo > hi) std::swap(lo, hi);
  const double f_lo = mathieu_hill_determinant(lo, eps, c);
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double f = mathieu_hill_determinant(mid, eps, c);
    if ((f > 0) == (f_lo > 0))
      lo = mid;
    else
      hi = mid;
    if (hi - lo < 1e-15) break;
  }
  return 0.5 * (lo + hi);
}

}  // namespace flexcrank::analytic
