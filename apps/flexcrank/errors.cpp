#include "errors.h"

#include <cmath>
#include <iostream>

#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::cli {

void require_ok(const hb::SteadyState& s) {
  // Messages are built only on failure: this runs at every sweep point.
  auto at = [&] { return " at Omega = " + model::format_number(s.Omega) + " rad/s"; };
  switch (s.hb.status) {
    case hb::HbStatus::ok:
      break;
    case hb::HbStatus::singular:
      // What was measured, not a guess at the cause.
      throw NumericalFailure("harmonic-balance system is singular" + at() + ": " +
                             (std::isfinite(s.hb.rcond)
                                  ? "reciprocal condition estimate " + model::format_number(s.hb.rcond) + " below " +
                                        model::format_number(hb::HarmonicBalance::kSingularRcond)
                                  : std::string("its factorisation holds non-finite numbers")) +
                             " (" + s.hb.method + ")");
    case hb::HbStatus::non_finite:
      throw NumericalFailure("harmonic balance produced NaN or Inf" + at());
  }
  if (!s.derived.coefficients.allFinite()) {
    throw NumericalFailure("derived outputs are NaN or Inf" + at());
  }
  if (s.has_floquet && !std::isfinite(s.floquet.max_multiplier)) {
    throw NumericalFailure("Floquet multipliers are NaN or Inf" + at());
  }
}

void warn_if_unstable(const hb::SteadyState& s) {
  if (s.has_floquet && !s.floquet.stable) {
    std::cerr << "flexcrank: warning: the periodic steady state at Omega = " << model::format_number(s.Omega)
              << " rad/s is unstable (largest Floquet multiplier " << model::format_number(s.floquet.max_multiplier)
              << " > 1)\n";
  }
}

void warn_if_large_slope(double max_slope, double Omega) {
  if (max_slope > hb::kMaxSlopeForSecondOrder) {
    std::cerr << "flexcrank: warning: the rod's slope reaches " << model::format_number(max_slope)
              << " rad at Omega = " << model::format_number(Omega) << " rad/s: above " << hb::kMaxSlopeForSecondOrder
              << " rad the small-slope expansion behind D_B_total and the linear strains lose accuracy\n";
  }
}

void warn_if_short_of_steady(int periods, const char* unit, double estimate, double tolerance) {
  if (estimate <= tolerance) return;
  std::cerr << "flexcrank: warning: after " << periods << " " << unit << (periods == 1 ? "" : "s")
            << " (--periods) the steady-state error estimate is ";
  if (std::isfinite(estimate)) {
    std::cerr << estimate << " (> " << tolerance << "): not yet the steady state\n";
  } else {
    std::cerr << "unknown (it needs two periods)\n";
  }
}

hb::PeriodicSolution solve_or_fail(const mechanism::PeriodicModel& m, mechanism::Kinematics k, int H, double Omega,
                                   const std::string& command) {
  const hb::HbResult r = hb::HarmonicBalance(m, k, H).solve(Omega);
  if (r.status != hb::HbStatus::ok) {
    throw NumericalFailure(command + ": harmonic balance failed at H = " + std::to_string(H));
  }
  return r.solution;
}

}  // namespace flexcrank::cli
