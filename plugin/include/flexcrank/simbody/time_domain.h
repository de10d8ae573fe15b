#pragma once
/// @file
/// Periodic steady state of the Simbody slider-crank by time integration.
///
/// Start on the rigid motion at rest deformation and integrate period after
/// period, sampling each one; the Fourier coefficients of successive periods
/// differ by d. Transients decay like mu^k (mu the largest Floquet
/// multiplier, from flexcrank's Floquet analysis of the same model), so the
/// error left in the last period is about d mu / (1 - mu): that estimate, not
/// d, is reported and compared with the tolerance.

#include <string>

#include "flexcrank/hb/periodic_solution.h"
#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::simbody {

/// Names accepted by make_integrator().
inline constexpr const char* kIntegrators[] = {"rk-merson", "rk3", "rk-feldberg", "rk2", "cpodes",
                                               "verlet", "semi-explicit-euler2", "explicit-euler"};

/// Whether name is one of kIntegrators.
bool is_integrator(const std::string& name);
/// The names of kIntegrators joined by sep.
std::string integrator_names(const char* sep);

struct TimeDomainOptions {
  std::string integrator = "cpodes";
  double accuracy = 1e-9;       ///< integrator accuracy (relative)
  double fixed_step = 0;        ///< > 0: fixed step size [s] (no error control)
  int periods = 0;              ///< > 0: exactly this many periods; 0: until converged
  int max_periods = 2000;       ///< cap for the convergence loop
  double tolerance = 1e-8;      ///< steady-state error estimate to reach (relative)
  double max_cpu_s = 60;        ///< CPU-time cap [s]
  long max_steps = 50000000;    ///< integrator step cap
  int harmonics = 12;           ///< harmonics of the reported steady state
  int samples = 64;             ///< samples per period (> 2 H)
};

struct TimeDomainStats {
  long steps_taken = 0, steps_attempted = 0, realizations = 0, error_test_failures = 0, projections = 0;
};

struct TimeDomainResult {
  enum class Status { ok, not_converged, cpu_limit, step_limit, integrator_failed, diverged } status = Status::ok;
  std::string message;          ///< one line for every status but ok
  double time_reached = 0;      ///< [s]
  int periods = 0;              ///< periods integrated
  hb::PeriodicSolution steady;  ///< the last period (independent dofs)
  Eigen::MatrixXd last_period;  ///< its samples: row i at t = (periods - 1 + i / samples) T
  double difference = 0;        ///< d: last two periods, relative to the largest coefficient
  double floquet_multiplier = 0;
  double error_estimate = 0;    ///< d mu / (1 - mu)
  TimeDomainStats stats;
  double cpu_s = 0;
  std::string representation;   ///< "consistent (mass-orthonormal carriers)" or "node-body (lumped)"
};

/// Steady state at Omega of the Simbody representation chosen by the
/// model's mass model (consistent -> mass-orthonormal carriers, lumped ->
/// node bodies). @throws std::invalid_argument for an unknown integrator or
/// bad options.
TimeDomainResult time_domain_steady_state(const mechanism::PeriodicModel& model, double Omega,
                                          const TimeDomainOptions& options);

const char* to_string(TimeDomainResult::Status s);

}  // namespace flexcrank::simbody
