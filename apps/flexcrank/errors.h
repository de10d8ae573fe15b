#pragma once
// How the flexcrank tool fails: exit statuses, the numerical-failure error,
// and the checks every steady state passes before it is printed.

#include <stdexcept>

#include "flexcrank/hb/steady_state.h"

namespace flexcrank::cli {

/// Exit statuses (README "Exit status").
enum Exit : int { kOk = 0, kBadInput = 2, kNumericalFailure = 3 };

/// A numerical failure: reported in one line, exit status 3. Bad input is
/// model::InputError (exit status 2).
class NumericalFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws NumericalFailure unless the steady state is usable.
void require_ok(const hb::SteadyState& s);
/// One-line warning on stderr for an unstable steady state.
void warn_if_unstable(const hb::SteadyState& s);
/// A warning line when the rod's largest slope (derived_outputs) at crank
/// speed Omega is above hb::kMaxSlopeForSecondOrder: D_B_total is then
/// outside its range.
void warn_if_large_slope(double max_slope, double Omega);
/// A warning line when exactly `periods` periods (--periods) end above the
/// steady state's tolerance: the estimate, or that one period has none
/// (estimate not finite). `unit` names one period ("revolution", "turn").
void warn_if_short_of_steady(int periods, const char* unit, double estimate, double tolerance);
/// Harmonic balance with H harmonics at Omega; NumericalFailure naming the
/// subcommand and H when it fails.
hb::PeriodicSolution solve_or_fail(const mechanism::PeriodicModel& m, mechanism::Kinematics k, int H, double Omega,
                                   const std::string& command);

}  // namespace flexcrank::cli
