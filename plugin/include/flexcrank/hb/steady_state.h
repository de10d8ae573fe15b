#pragma once
/// @file
/// The engine's answer at one crank speed: harmonic balance, the derived
/// outputs (v_{n+1}, D_B, D_B_total) and the Floquet check.

#include <string>
#include <vector>

#include "flexcrank/hb/floquet.h"
#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/hb/periodic_solution.h"
#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::hb {

/// The derived outputs of a steady state, with the exact kinematics for
/// either variant (the slider condition itself is exact geometry), fitted to
/// the solution's H harmonics (columns "v_<n+1>", "D_B", "D_B_total"):
/// - v_{n+1} = tan(phi) u_{n+1};
/// - D_B = u_{n+1} / cos(phi), the linear part of the slider's displacement
///   from its rigid position (the rod's axial stretch only);
/// - D_B_total = (u_{n+1} - f) / cos(phi), the displacement to second order,
///   with the end shortening f = int v'^2 / 2 ds of the bent rod
///   (fe::RodMesh::foreshortening; docs/model.md "Slider displacement to
///   second order").
/// Pinned: all three are zero (B does not move).
/// @param max_slope if not null, receives the largest |v'| over the sampled
///   period [rad]: the expansion behind D_B_total needs |v'| << 1.
PeriodicSolution derived_outputs(const mechanism::PeriodicModel& model, const PeriodicSolution& x,
                                 double* max_slope = nullptr);

/// The derived outputs of one state: independent dofs x at crank angle
/// theta (definitions as in derived_outputs).
struct DerivedAt {
  double v_B = 0, D_B = 0, D_B_total = 0;  ///< [m]
  double max_slope = 0;                    ///< largest |v'| along the rod [rad]
};
DerivedAt derived_at(const mechanism::PeriodicModel& model, const Eigen::Ref<const Eigen::VectorXd>& x, double theta);

/// The amplitudes A_p of x's columns, then of derived's: one row per dof and
/// derived output, as the CLI's tables list them.
Eigen::VectorXd amplitudes(const PeriodicSolution& x, const PeriodicSolution& derived);

/// Above this centre-line slope [rad] the second-order slider displacement
/// is outside its range: the next term of the end shortening is v'^2 / 12
/// relative to f (1e-3 at 0.1 rad), and the linear strains themselves lose
/// accuracy at the same order.
inline constexpr double kMaxSlopeForSecondOrder = 0.1;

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
  double max_slope = 0;  ///< largest |v'| over the period [rad] (derived_outputs)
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
