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

/// The cheapest element count and harmonics meeting a target error
/// (issue 4 "--target-error"): each error source gets half of `tolerance`.
/// Truncation: the smallest H with 2 rho^H <= tolerance / 2 (coefficient
/// harmonics decay like rho^k; the response's fall in pairs, ~1.7 rho^H
/// after an even H, measured). Discretisation: meshes n = 1, 2, 4, ... 64
/// are solved (harmonic balance, H harmonics); each triple m, 2m, 4m gives
/// the order p (clamped to [1, 6]) and Richardson estimates of the three
/// meshes' errors; the first (cheapest) mesh whose estimate is below
/// tolerance / 2 is chosen. a_m is psi_1 (the
/// rotation at A, a dof of every mesh), per harmonic, relative to the
/// largest harmonic: the same measure as flexcrank workprecision.
/// Modal reduction gets what the chosen mesh leaves of its half,
/// tolerance / 2 - discretization_error: the fewest fixed-interface modes
/// whose reduced model differs from the full one on that mesh (same H,
/// same measure, computed) by no more, if it has fewer coordinates; else
/// no reduction (modes 0).
struct TargetChoice {
  int elements = 0, harmonics = 0;
  int modes = 0;                    ///< fixed-interface modes kept (0: full model)
  int coordinates = 0;              ///< size of the chosen model's equations
  double discretization_error = 0;  ///< estimated, of the chosen mesh
  double reduction_error = 0;       ///< reduced against full on the chosen mesh
  double truncation_error = 0;      ///< 2 rho^H
  double order = 0;                 ///< measured convergence order
  bool met = false;                 ///< false: 64 elements did not suffice
};
TargetChoice choose_for_target_error(const fe::BeamSection& section, const mechanism::SliderCrankKinematics& k,
                                     const mechanism::PeriodicModelOptions& options, double Omega,
                                     mechanism::Kinematics kinematics, double tolerance);
/// One case of a joint choice: a crank ratio, end condition and speed.
struct TargetCase {
  mechanism::SliderCrankKinematics kinematics;
  mechanism::PeriodicModelOptions options;
  double Omega = 0;
};
/// One model for several cases (a sweep: its speeds, lambdas and ends): H
/// for the largest lambda, the finest of the cases' meshes (each case's
/// estimate carried to it as C n^-p), and the fewest modes that meet every
/// case's slack.
TargetChoice choose_for_target_error(const fe::BeamSection& section, const std::vector<TargetCase>& cases,
                                     mechanism::Kinematics kinematics, double tolerance);

}  // namespace flexcrank::hb
