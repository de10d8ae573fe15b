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
  int steps = 0;                 ///< Radau IIA steps over the period
};

/// Default Radau IIA steps per period for Floquet analysis.
inline constexpr int kDefaultFloquetSteps = 64;

/// Floquet multipliers of the homogeneous part of `sys` (its forcing is
/// ignored), by the monodromy matrix of L-stable Radau IIA steps.
/// @throws std::runtime_error if the eigenvalue computation fails.
FloquetResult floquet(const mechanism::LinearPeriodicSystem& sys,
                      int steps = kDefaultFloquetSteps);

}  // namespace flexcrank::hb
