#pragma once
/// @file
/// Harmonic balance for the periodic linear system of a PeriodicModel.
///
/// Unknowns: complex harmonics X_k, k = 0..H, of
///   x(theta) = X_0 + sum_k 2 Re(X_k e^{i k theta})   (X_0 real),
/// i.e. c0 = X_0, a_k = -2 Im X_k, b_k = 2 Re X_k. Row k of the Galerkin
/// system is  sum_{m=-H..H} A_{k,m} X_m = F_k  with X_{-m} = conj(X_m) and
///   A_{k,m} = -m^2 Omega^2 M_{k-m} + i m Omega C_{k-m} + K_{k-m},
/// M_j, C_j, K_j the Fourier coefficients of M(t), C(t), K(t).
///
/// `linear` kinematics: the coefficients have harmonics 0 and 1 only, so the
/// system is block-tridiagonal in k (harmonic-major ordering): it is solved
/// by block elimination from k = H down to k = 1, then a real N x N solve for
/// X_0 (the only real-linear row), in O(H N^3).
/// `exact` kinematics: the coefficients' series decay like rho^j with
/// rho = lambda / (1 + sqrt(1 - lambda^2)); the system is nearly dense. It is
/// solved by a stationary iteration preconditioned with its own
/// block-tridiagonal part (harmonics 0 and +-1 of the exact coefficients, a
/// closer preconditioner than the `linear` model), each sweep reducing the
/// error by about rho^2; a dense LU of the whole system is the fallback
/// when the iteration does not contract, and the reference for the
/// singularity check.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flexcrank/hb/periodic_solution.h"
#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::hb {

/// rho = lambda / (1 + sqrt(1 - lambda^2)): the decay rate of the exact
/// kinematics' Fourier series (tan(phi) ~ sum rho^k sin(k theta)).
double coefficient_decay_rate(double lambda);

/// Samples per period (a power of two, at least `minimum` and > 2 J) such
/// that aliasing onto harmonics <= J of the exact kinematics' series
/// (decaying like rho^k) stays below 1e-17 relative: rho^(n - J) <= 1e-17.
int alias_free_samples(double lambda, int J, int minimum);

/// Truncation tolerance of the default number of harmonics.
inline constexpr double kDefaultHarmonicTolerance = 1e-12;

/// Default number of harmonics: the smallest H with rho^(H+1) <= tolerance,
/// clamped to [2, 64] (the response's harmonics decay like the forcing's,
/// away from resonances of the higher harmonics).
int default_harmonics(double lambda, double tolerance = kDefaultHarmonicTolerance);

/// Upper bound of the memory [bytes] a HarmonicBalance with N dofs and H
/// harmonics may allocate: the coefficient harmonics (per group and power of
/// Omega), the per-Omega blocks, the block elimination, and the dense
/// fallback ((2H+1) N)^2 complex. For refusing impossible requests up front.
double estimate_memory_bytes(int N, int H, mechanism::Kinematics k);

/// Rough CPU time [s] of one sweep point with N dofs and H harmonics on the
/// reference machine (docs/benchmarks.md): harmonic balance O(H N^3) and, if
/// asked, a Floquet analysis O(N^3), scaled from the measured 64 us
/// (linear), 513 us (exact) and 2.3 ms (Floquet) at N = 12, H = 8 and
/// doubled for safety. For refusing impossible requests up front.
double estimate_cpu_seconds(int N, int H, mechanism::Kinematics k, bool floquet);

enum class HbStatus {
  ok,
  singular,    ///< the Galerkin matrix is singular to working precision
  non_finite,  ///< NaN or Inf in the result
};
const char* to_string(HbStatus s);

struct HbResult {
  HbStatus status = HbStatus::ok;
  PeriodicSolution solution;
  std::string method;  ///< "block-tridiagonal", "preconditioned-iteration" or "dense-lu"
  int iterations = 0;  ///< preconditioned sweeps (exact kinematics)
  double update = 0;   ///< last relative update of the iteration
  /// Singularity indicator of the factorisation used: over the blocks of the
  /// elimination, the smallest pivot ratio, or Eigen's reciprocal condition
  /// estimate where that ratio is below 1e-9; for the dense LU its estimate.
  double rcond = 1;
};

class HarmonicBalance {
 public:
  /// Fourier-transforms the model's coefficients once (they depend on Omega
  /// only through powers of Omega). @param harmonics H in [1, 64].
  /// @throws std::invalid_argument otherwise.
  HarmonicBalance(const mechanism::PeriodicModel& model, mechanism::Kinematics k, int harmonics);
  /// It keeps a reference to the model: a temporary would dangle.
  HarmonicBalance(const mechanism::PeriodicModel&& model, mechanism::Kinematics k, int harmonics) = delete;

  int harmonics() const { return H_; }
  int coefficient_harmonics() const { return J_; }
  int samples() const { return samples_; }
  mechanism::Kinematics kinematics() const { return k_; }
  const mechanism::PeriodicModel& model() const { return model_; }

  /// Steady state at crank speed Omega [rad/s] (> 0).
  HbResult solve(double Omega) const;

  /// Relative threshold below which a factorisation counts as singular.
  static constexpr double kSingularRcond = 1e-13;

  /// Per-Omega coefficient harmonics (implementation detail).
  struct Blocks;

 private:
  Blocks combine(double Omega) const;

  const mechanism::PeriodicModel& model_;
  mechanism::Kinematics k_;
  int H_, J_, N_, samples_;
  // coef_[g][p][j]: harmonic j of the terms of group g (0 M, 1 C, 2 K) with
  // Omega power p; empty when the group has no such terms.
  std::array<std::array<std::vector<Eigen::MatrixXcd>, 3>, 3> coef_;
  std::vector<Eigen::VectorXcd> force_;  // harmonics of F / Omega^2
};

}  // namespace flexcrank::hb
