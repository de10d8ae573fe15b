#include "errors.h"

#include <cmath>
#include <iostream>

#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::cli {

void require_ok(const hb::SteadyState& s) {
  const std::string w = model::format_number(s.Omega);
  switch (s.hb.status) {
    case hb::HbStatus::ok:
      break;
    case hb::HbStatus::singular:
      throw NumericalFailure("harmonic-balance system is singular at Omega = " + w + " rad/s (reciprocal condition " +
                             model::format_number(s.hb.rcond) + "): an undamped resonance");
    case hb::HbStatus::non_finite:
      throw NumericalFailure("harmonic balance produced NaN or Inf at Omega = " + w + " rad/s");
  }
  if (!s.derived.coefficients.allFinite()) {
    throw NumericalFailure("derived outputs are NaN or Inf at Omega = " + w + " rad/s");
  }
  if (s.has_floquet && !std::isfinite(s.floquet.max_multiplier)) {
    throw NumericalFailure("Floquet multipliers are NaN or Inf at Omega = " + w + " rad/s");
  }
}

void warn_if_unstable(const hb::SteadyState& s) {
  if (s.has_floquet && !s.floquet.stable) {
    std::cerr << "flexcrank: warning: the periodic steady state at Omega = " << model::format_number(s.Omega)
              << " rad/s is unstable (largest Floquet multiplier " << model::format_number(s.floquet.max_multiplier)
              << " > 1)\n";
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
