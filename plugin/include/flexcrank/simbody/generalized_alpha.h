#pragma once
/// @file
/// A fixed-step implicit integrator for Simbody multibody systems: the
/// generalized-alpha method (Chung and Hulbert; in the first-order form of
/// Arnold and Bruels for u' = udot(t, q, u)) with a modified Newton
/// iteration whose matrix is reused across steps.
///
/// Simbody computes everything mechanical: every iterate is a state whose
/// accelerations come from realize(Acceleration) (forces, constraint
/// multipliers, prescribed motion). The integrator only chooses q and u.
/// Per step, with a_n the method's acceleration-like variable and x the
/// unknown udot_(n+1) of the free (non-prescribed) speeds:
///
///     (1 - alpha_m) a_(n+1) + alpha_m a_n = (1 - alpha_f) x + alpha_f udot_n
///     q_(n+1) = q_n + h u_n + h^2 ((1/2 - beta) a_n + beta a_(n+1))
///     u_(n+1) = u_n + h ((1 - gamma) a_n + gamma a_(n+1))
///     R(x) = x - udot(t_(n+1), q_(n+1)(x), u_(n+1)(x)) = 0
///
/// with alpha_m = (2 rho - 1) / (rho + 1), alpha_f = rho / (rho + 1),
/// gamma = 1/2 + alpha_f - alpha_m, beta = (gamma + 1/2)^2 / 4 from the
/// spectral radius rho = rho_infinity in [0, 1] at h omega -> infinity:
/// second order, unconditionally stable on linear problems, the high modes
/// damped to rho per step (rho = 1: no numerical damping). The Newton matrix
/// I - beta' h^2 J_q - gamma' h J_u (beta' = beta (1 - alpha_f) /
/// (1 - alpha_m), gamma' likewise) is built from a finite-difference
/// Jacobian of udot (two realizations per free speed), taken at the
/// predicted end of the step (in Ground a beam's stiff directions turn with
/// its chords: a Jacobian from the step's start is off by a whole step's
/// turn, which the stiff-to-soft ratio magnifies), and kept until the
/// iteration contracts too slowly: then it is refreshed, and if that does
/// not help the step is halved. z states
/// (work ledgers, say) follow the trapezoidal rule. After each step the
/// prescribed q and u are set and the position and velocity constraints
/// projected (Simbody's project, only where they exceed the tolerance); a
/// system with no constraint equations in use sets its prescribed motion
/// only when the state is read (state(), realized_state()), since the next
/// step sets it anyway.
///
/// Needs qdot = u (every mobilizer with as many q as u and N = I: Pin,
/// Slider, Planar, Translation, ...); initialize() refuses other systems.

#include <string>
#include <vector>

#include <Simbody.h>
#include <Eigen/Core>
#include <Eigen/LU>

#include "flexcrank/simbody/fixed_step.h"
#include "flexcrank/simbody/integrators.h"
#include "flexcrank/simbody/radau_iia.h"

namespace flexcrank::simbody {

/// generalized-alpha's options: the fixed-step methods' (FixedStepOptions)
/// and its own.
struct GeneralizedAlphaOptions : FixedStepOptions {
  double rho_infinity = 0.8;  ///< high-frequency spectral radius, [0, 1]
  /// > 0: a fresh Jacobian every that many steps. With fixed_iterations it
  /// makes a step a smooth function of its start; 0: refresh when slow.
  int jacobian_interval = 0;
};

class GeneralizedAlpha : public FixedStepIntegrator {
 public:
  using Stats = FixedStepStats;
  /// @throws std::invalid_argument for options out of range.
  GeneralizedAlpha(const SimTK::MultibodySystem& system, const GeneralizedAlphaOptions& options = {});

  /// Starts from `start` (prescribed motion applied, constraints
  /// projected, realized through Acceleration: a_0 = udot_0).
  /// @throws std::invalid_argument when qdot != u for some mobilizer.
  void initialize(const SimTK::State& start) override;

 private:
  struct Coefficients {
    double alpha_m, alpha_f, beta, gamma;
  };
  bool attempt(double h, bool whole) override;
  void accept(double h) override;   // the step to xall_: projected, the new step n
  bool iterate(double h);           // Newton from the predictor; xall_ on success
  void place(double h);             // s_ at the xall_ iterate: time, q, u, prescribed motion
  void set_iterate(double h);       // the same, realized through Acceleration
  void predict(double h);           // xall_: udot extrapolated from the last two steps
  void refresh_jacobian(double h);  // at the predicted end of a step of h
  void factor(double h);

  GeneralizedAlphaOptions o_;
  Coefficients c_{};
  SimTK::Vector a0_, ud0_, zd0_;  // accepted step n (its q, u, z: FixedStepIntegrator's)
  SimTK::Vector ud_previous_;     // udot at step n - 1, h_previous_ before n (0: none)
  double h_previous_ = 0;
  long index_ = 0;           // accepted steps since initialize()
  SimTK::Vector xall_;       // udot_(n+1): the unknowns at the free speeds, the known ones elsewhere
  Eigen::MatrixXd Jq_, Ju_;  // d udot_free / d q_free, d u_free
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  double factored_h_ = 0, jacobian_h_ = 0;  // the step the matrix, the Jacobian were made for
  bool jacobian_fresh_ = false, have_jacobian_ = false;
};

/// A run's fixed-step settings, as a user gives them: steps and Jacobians
/// per period of the motion, the spectral radius, and Newton's tolerance
/// relative to a characteristic length of the mechanism. Radau IIA
/// (radau_options) takes the steps, iterations, tolerance and smoothness;
/// the spectral radius and the Jacobians a period are generalized-alpha's
/// only (Radau keeps a matrix per step of the period).
struct AlphaStepping {
  /// At least this many equal steps a period, rounded up to a whole number
  /// per sample interval.
  int steps_per_period = 800;
  double rho_infinity = 0.8;  ///< its high-frequency spectral radius, [0, 1]
  /// Newton iterations a step (FixedStepOptions::fixed_iterations;
  /// 0: to the tolerance) and fresh Jacobians a period (at sample
  /// instants, the same ones every period; 0: only when Newton is slow).
  int iterations = 2, jacobians_per_period = 8;
  /// Newton's position tolerance relative to the characteristic length
  /// (FixedStepOptions::position_tolerance).
  double newton_tolerance = 1e-8;
  /// FixedStepOptions::smooth (set by shooting for its monodromy).
  bool smooth = false;
};

/// The options and step `a` gives for a mechanism of characteristic length `length`
/// sampled `interval` apart over a period `period` (both in seconds): the
/// tolerances (Newton's and the constraints', kConstraintToleranceFactor
/// times Newton's), the iterations, and the Jacobian interval in steps
/// (every d-th sample, d the divisor of the samples per period nearest
/// samples / jacobians_per_period). Weights and blocks are the caller's.
/// The step is interval / ceil(steps_per_period interval / period).
struct AlphaPlan {
  GeneralizedAlphaOptions options;
  double h_max = 0;  ///< the step [s]
  /// The steps a period when the period is a whole number of sample
  /// intervals (to 1e-9), so that the steps fall at the same places every
  /// period; else 0 (RadauOptions::period_steps).
  int period_steps = 0;
};
/// Radau IIA's options for the same plan: its tolerances, iterations,
/// smoothness, weights and sparsity, and its period's steps.
RadauOptions radau_options(const AlphaPlan& plan);
/// @throws std::invalid_argument for no steps or a length, period or
/// interval that is not positive.
AlphaPlan alpha_plan(const AlphaStepping& a, double length, double period, double interval);

}  // namespace flexcrank::simbody
