#pragma once
// Locates an undamped resonance of a harmonic-balance system: the crank speed
// where the Galerkin matrix is singular, by the secant method on 1 / x (x the
// largest coefficient, which changes sign through the pole). Used by the
// tests that check the singular-system report.

#include <cmath>

#include "flexcrank/hb/harmonic_balance.h"

namespace flexcrank::testing {

inline double find_resonance(const hb::HarmonicBalance& hb, double guess) {
  int row = -1, col = -1;
  auto g = [&](double W) {
    const hb::HbResult r = hb.solve(W);
    if (r.status != hb::HbStatus::ok) return 0.0;
    if (col < 0) r.solution.coefficients.cwiseAbs().maxCoeff(&row, &col);
    return 1.0 / r.solution.coefficients(row, col);
  };
  double a = guess * (1 - 1e-3), b = guess * (1 + 1e-3);
  double ga = g(a), gb = g(b);
  for (int it = 0; it < 60 && std::abs(b - a) > 1e-15 * guess && gb != 0.0; ++it) {
    const double c = b - gb * (b - a) / (gb - ga);
    a = b;
    ga = gb;
    b = c;
    gb = g(b);
  }
  return b;
}

}  // namespace flexcrank::testing
