#pragma once
// Shared by the harmonic-balance strategies (not installed).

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

// Singularity indicator gate: factorisations whose pivot ratio is below it
// get a condition estimate (see HbResult::rcond).
inline constexpr double kRcondGate = 1e-9;

}  // namespace flexcrank::hb
