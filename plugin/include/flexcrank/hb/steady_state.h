#pragma once
/// @file
/// The engine's answer at one crank speed: harmonic balance, the derived
/// outputs (v_{n+1}, D_B) and the Floquet check.

#include <string>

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
  int harmonics = 0;        ///< 0: default_harmonics(lambda)
  bool stability = true;    ///< run the Floquet check
  int floquet_steps = kDefaultFloquetSteps;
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

/// Number of harmonics that options resolve to for this model.
int resolved_harmonics(const mechanism::PeriodicModel& model, const SteadyStateOptions& o);

}  // namespace flexcrank::hb
