#pragma once
/// @file
/// The cheapest model (elements, harmonics, modal reduction) that meets an
/// error budget for the periodic steady state (`--target-error`).

#include <vector>

#include "flexcrank/fe/beam_section.h"
#include "flexcrank/fe/rod_mesh.h"
#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::hb {

/// The cheapest element count and harmonics meeting a target error
/// (README "--target-error"): each error source gets half of `tolerance`.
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

/// The cases of a joint choice: every crank speed of `omegas` at every crank
/// ratio of `lambdas` (empty: the base kinematics' own) and end of `ends`
/// (empty: the base options' own), the rod length and every other option
/// those of the base. Order: lambda, then end, then speed.
/// @throws std::invalid_argument for a crank ratio outside (0, 1).
std::vector<TargetCase> target_cases(const mechanism::SliderCrankKinematics& kinematics,
                                     const mechanism::PeriodicModelOptions& options, const std::vector<double>& omegas,
                                     const std::vector<double>& lambdas,
                                     const std::vector<fe::BoundaryCondition>& ends);

}  // namespace flexcrank::hb
