#pragma once
/// @file
/// Floquet stability of the homogeneous periodic system.

#include <Eigen/Core>

#include "flexcrank/mechanism/linear_periodic_system.h"

namespace flexcrank::hb {

struct FloquetResult {
  Eigen::VectorXcd multipliers;  ///< eigenvalues of the monodromy matrix
  double max_multiplier = 0;     ///< largest |mu|
  double exponent = 0;           ///< log(max |mu|) / T [1/s]
  bool stable = false;           ///< max |mu| < 1: the steady state attracts
  int steps = 0;                 ///< Radau IIA steps over the period (final)
  /// |max|mu|(steps) - max|mu|(steps / 2)|: the error estimate of max|mu|.
  double error_estimate = 0;
  bool converged = false;  ///< error_estimate <= tolerance
};

/// Initial Radau IIA steps per period for Floquet analysis.
inline constexpr int kDefaultFloquetSteps = 64;
/// Tolerance on the largest |multiplier|, relative to max(1, |mu|).
inline constexpr double kDefaultFloquetTolerance = 1e-6;
/// Step doubling stops here (the result is then reported unconverged).
inline constexpr int kMaxFloquetSteps = 8192;

/// Floquet multipliers of the homogeneous part of `sys` (its forcing is
/// ignored), by the monodromy matrix of L-stable Radau IIA steps. Radau
/// IIA damps resolved oscillations slightly (|R(iy)| < 1), which biases
/// |mu| low, towards "stable": the step count therefore starts at `steps`
/// and doubles until max|mu| changes by at most tolerance * max(1, max|mu|).
/// @throws std::runtime_error if the eigenvalue computation fails.
FloquetResult floquet(const mechanism::LinearPeriodicSystem& sys, int steps = kDefaultFloquetSteps,
                      double tolerance = kDefaultFloquetTolerance);

/// A starting step count that resolves an oscillation of angular frequency
/// omega [rad/s] over the period T with h omega ~ 0.3 (where Radau IIA's
/// per-period error in |mu| is ~1e-5), as a power of two in [32, 4096].
int initial_floquet_steps(double omega, double T);

/// One monodromy with exactly `steps` steps (no refinement).
FloquetResult floquet_fixed_steps(const mechanism::LinearPeriodicSystem& sys, int steps);

/// The eigenvalues of a monodromy matrix: Eigen's real Schur form, or the
/// complex Schur form where the real QR iteration does not converge (seen
/// once: pinned, light damping, lambda 0.05, 6223 rad/s, under one compiler
/// and not another). real_iterations > 0 caps the real iteration's total
/// (a test reaches the fallback with it); 0 leaves Eigen's default.
/// @throws std::runtime_error when neither converges.
Eigen::VectorXcd monodromy_multipliers(const Eigen::MatrixXd& Phi, int real_iterations = 0);

}  // namespace flexcrank::hb
