#pragma once
/// @file
/// Periodic steady state of the Simbody slider-crank by time integration.
///
/// Two methods (TimeDomainOptions::steady):
/// - periods: start on the rigid motion at rest deformation and integrate
///   period after period, sampling each one; the Fourier coefficients of
///   successive periods differ by d. Transients decay like mu^k (mu the
///   largest Floquet multiplier, from flexcrank's Floquet analysis of the same
///   model), so the error left in the last period is about d mu / (1 - mu):
///   that estimate, not d, is reported and compared with the tolerance.
/// - shooting: Newton on the periodicity condition z = Phi_T(z) for the
///   independent dofs and rates z at theta = 0. The monodromy matrix comes
///   from Simbody's own integration (one period from the rest state and one
///   per perturbed component of z, by differences: the model is linear in
///   the deformation, so these are exact but for integrator error); each
///   Newton step solves (I - Psi) dz = Phi_T(z) - z and integrates one more
///   period from the corrected z. The error estimate is the size of the last
///   correction, relative to the largest deformation of the period. Its
///   eigenvalues give the largest Floquet multiplier (reported). Costs
///   2 N + 2 or so periods whatever the damping: the way to steady states of
///   lightly damped models, whose transients last thousands of periods.
///
/// Every sample of the reported period carries the independent dofs, the
/// slider displacement D_B and the physical crank torque
/// (SliderCrankSystem::crank_torque).

#include <functional>
#include <string>

#include "flexcrank/hb/periodic_solution.h"
#include "flexcrank/mechanism/periodic_model.h"
#include "flexcrank/simbody/integrators.h"  // kIntegrators, is_integrator

namespace flexcrank::simbody {

/// Memory [bytes] the Simbody rod of `elements` elements needs, estimated:
/// ~24 dense matrices over the 3 (n + 1) nodal dofs (the rod's full-space
/// and free-dof copies, the carriers' factors), 8 bytes each.
double estimate_memory_bytes(int elements);
/// CPU time [s] of `steps` fixed steps on a model of `coordinates`
/// equations, a lower bound: one realization per step at the 3e-5 s
/// measured for 4 elements (12 coordinates), growing like N^2 for the dense
/// rod force.
double estimate_fixed_step_cpu_seconds(double steps, int coordinates);

enum class SteadyMethod { periods, shooting };
const char* to_string(SteadyMethod m);

struct TimeDomainOptions {
  SteadyMethod steady = SteadyMethod::periods;
  int max_newton = 4;  ///< shooting: Newton corrections at most
  std::string integrator = "cpodes";
  double accuracy = 1e-9;     ///< integrator accuracy (relative)
  double fixed_step = 0;      ///< > 0: fixed step size [s] (no error control)
  int periods = 0;            ///< > 0: exactly this many periods; 0: until converged
  int max_periods = 2000;     ///< cap for the convergence loop
  double tolerance = 1e-8;    ///< steady-state error estimate to reach (relative)
  double max_cpu_s = 60;      ///< CPU-time cap [s]
  long max_steps = 50000000;  ///< integrator step cap
  int harmonics = 12;         ///< harmonics of the reported steady state
  int samples = 64;           ///< samples per period (> 2 H)
  /// Called after every integrated period with the periods so far and the
  /// most the method will integrate (periods: the period count or its cap;
  /// shooting: 2 N + 2 + max_newton), e.g. for a progress bar. May be empty.
  std::function<void(int done, int most)> on_period;
};

struct TimeDomainStats {
  long steps_taken = 0, steps_attempted = 0, realizations = 0, error_test_failures = 0, projections = 0;
  int integrator_warnings = 0;  ///< lines CPodes printed on stderr (captured, not shown)
};

struct TimeDomainResult {
  enum class Status {
    ok,
    not_converged,
    cpu_limit,
    step_limit,
    integrator_failed,
    diverged,
    singular
  } status = Status::ok;
  std::string message;      ///< one line for every status but ok
  double time_reached = 0;  ///< [s]
  SteadyMethod method = SteadyMethod::periods;
  int periods = 0;                      ///< periods integrated (all of them, for shooting)
  int newton_iterations = 0;            ///< shooting only
  hb::PeriodicSolution steady;          ///< the reported period (independent dofs)
  Eigen::VectorXd sample_times;         ///< its sample times [s]: start + i T / samples
  Eigen::MatrixXd last_period;          ///< its samples, one row per sample time
  Eigen::VectorXd slider_displacement;  ///< D_B at the sample times [m]
  Eigen::VectorXd crank_torque;         ///< physical crank torque at the sample times [N m]
  double difference = 0;                ///< periods: d, last two periods relative to the largest coefficient
  double floquet_multiplier = 0;        ///< periods: from hb::floquet; shooting: from Simbody's monodromy
  bool stable = true;                   ///< floquet_multiplier < 1
  double error_estimate = 0;            ///< periods: d mu / (1 - mu); shooting: last correction
  TimeDomainStats stats;
  double cpu_s = 0;
  std::string representation;  ///< "consistent (mass-orthonormal carriers)" or "node-body (lumped)"
};

/// Steady state at Omega of the Simbody representation chosen by the
/// model's mass model (consistent -> mass-orthonormal carriers, lumped ->
/// node bodies; make_slider_crank_system()). @throws std::invalid_argument
/// for an unknown integrator or bad options.
TimeDomainResult time_domain_steady_state(const mechanism::PeriodicModel& model, double Omega,
                                          const TimeDomainOptions& options);

const char* to_string(TimeDomainResult::Status s);

}  // namespace flexcrank::simbody
