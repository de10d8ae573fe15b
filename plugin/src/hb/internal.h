#pragma once
// Shared by the harmonic-balance strategies (not installed).

#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Core>

#include "flexcrank/hb/harmonic_balance.h"

namespace flexcrank::hb {

// The coefficients at one crank speed, stored sparse: M(j, e) is harmonic j
// (0..J) of entry e of M(t) (HarmonicBalance::entries_), likewise C and K.
struct HarmonicBalance::Blocks {
  double Omega = 0;
  Eigen::MatrixXcd M, C, K;
  std::vector<Eigen::VectorXcd> F;  // harmonics k = 0..H of F(t)
};

// The PeriodicSolution rows (c_0, a_1, b_1, ..., a_H, b_H) of complex
// harmonics X_0..X_H: c_0 = X_0, a_k = -2 Im X_k, b_k = 2 Re X_k.
Eigen::MatrixXd rows_of(const std::vector<Eigen::VectorXcd>& X);

// Singularity indicator of a factorisation (HbResult::rcond). The smallest
// over largest pivot magnitude is free but overestimates the reciprocal
// condition number (it read 1e-12 at an exact resonance); a condition
// estimate costs several extra solves. So the estimate is computed only for
// factorisations whose pivot ratio is below kRcondGate (at an exact
// resonance the ratio read 1e-12 with a true 1e-16: the gate keeps 4 orders
// above the 1e-13 singularity threshold). Non-finite reads as 0.
inline constexpr double kRcondGate = 1e-9;
template <class Estimate>
double singularity_indicator(double pivot_ratio, Estimate estimate) {
  if (pivot_ratio >= kRcondGate) return pivot_ratio;
  const double r = estimate();
  return std::isfinite(r) ? r : 0.0;
}

}  // namespace flexcrank::hb
