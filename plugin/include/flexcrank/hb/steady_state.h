#pragma once
/// @file
/// The engine's answer at one crank speed: harmonic balance, the derived
/// outputs (v_{n+1}, D_B) and the Floquet check.

#include <string>
#include <vector>

#include "flexcrank/hb/floquet.h"
#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/hb/periodic_solution.h"
#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::hb {

/// v_{n+1} = tan(phi) u_{n+1} and the slider displacement from its rigid
/// position D_B = u_{n+1} / cos(phi), with the exact kinematics for either
/// variant (the slider condition itself is exact geometry), truncated to the
/// solution's H harmonics. Pinned: both are zero. Columns "v_<n+1>", "D_B".
PeriodicSolution derived_outputs(const mechanism::PeriodicModel& model, const PeriodicSolution& x);

struct SteadyStateOptions {
  mechanism::Kinematics kinematics = mechanism::Kinematics::exact;
  int harmonics = 0;      ///< 0: default_harmonics(lambda)
  bool stability = true;  ///< run the Floquet check
  /// Initial Radau IIA steps per period; 0: default_floquet_steps() (then
  /// doubled until converged).
  int floquet_steps = 0;
};

struct SteadyState {
  double Omega = 0;
  HbResult hb;
  PeriodicSolution derived;
  bool has_floquet = false;
  FloquetResult floquet;
};

/// Steady state at Omega for a HarmonicBalance built once (sweeps).
SteadyState solve_steady_state(const HarmonicBalance& hb, double Omega, const SteadyStateOptions& o);

/// Initial Floquet steps at crank speed Omega: enough to resolve the
/// least-damped mode at rest (Rayleigh damping, modal decay rate
/// (alpha + beta w^2) / 2, the slow root of an overdamped mode), which carries
/// the largest multiplier; 32 if even that mode decays by more than
/// kDefaultFloquetTolerance within one period.
int default_floquet_steps(const mechanism::PeriodicModel& model, double Omega);

/// Number of harmonics that options resolve to for this model.
int resolved_harmonics(const mechanism::PeriodicModel& model, const SteadyStateOptions& o);

}  // namespace flexcrank::hb
