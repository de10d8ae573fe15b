#pragma once
/// @file
/// Radau IIA (3 stages, order 5, L-stable and stiffly accurate) for linear
/// second-order systems M(t) x'' + C(t) x' + K(t) x = F(t), written on the
/// stage accelerations so that only 3N x 3N systems are solved. For a linear
/// system one step is an affine map y_{n+1} = Phi_n y_n + p_n, y = (x, x');
/// its L-stability makes it exact in the limit of stiff decaying modes
/// (Hairer & Wanner, Solving ODEs II, IV.5), which the default heavy
/// Rayleigh damping needs: an explicit RK4 blows up there, and the
/// trapezoidal rule (A- but not L-stable) keeps those modes at |mu| ~ 1.

#include <Eigen/Core>

#include "flexcrank/hb/periodic_solution.h"
#include "flexcrank/mechanism/linear_periodic_system.h"

namespace flexcrank::hb {

/// The affine step map of one Radau IIA step from t to t + h.
struct StepMap {
  Eigen::MatrixXd Phi;  ///< 2N x 2N
  Eigen::VectorXd p;    ///< 2N
};
StepMap radau_step(const mechanism::LinearPeriodicSystem& sys, double t, double h, bool with_forcing);

/// Monodromy matrix Phi(T) of the homogeneous system, with `steps` equal
/// steps over one period.
Eigen::MatrixXd monodromy(const mechanism::LinearPeriodicSystem& sys, int steps);

/// Periodic steady state by exact shooting: y0 = (I - Phi(T))^{-1} p(T), then
/// one more period from y0 sampled at the step points and fitted with H
/// harmonics (steps > 2 H). @throws std::runtime_error if I - Phi(T) is
/// singular (a multiplier at 1).
PeriodicSolution time_domain_steady_state(const mechanism::LinearPeriodicSystem& sys, int steps, int H,
                                          std::vector<std::string> names);

}  // namespace flexcrank::hb
