#pragma once
// Closed forms for a uniform Timoshenko beam (tests/analytic).
//
// Simply supported (pinned-pinned) bending, mode m: v = V sin(k s),
// psi = Psi cos(k s), k = m pi / L, satisfies both boundary conditions
// exactly; substituting into
//   kGA (v'' - psi') = rhoA v_tt,   EI psi'' + kGA (v' - psi) = rhoI psi_tt
// gives det [[kGA k^2 - rhoA w^2, -kGA k], [-kGA k, EI k^2 + kGA - rhoI w^2]] = 0,
// a quadratic in w^2 whose lower root is the bending branch
// (Timoshenko 1921; Han, Benaroya & Wei, J. Sound Vib. 225 (1999) 935, eq. 48).
//
// Axial rod, E A u'' = rho A u_tt: fixed-free w_m = (2m - 1) pi / (2 L) sqrt(E / rho),
// fixed-fixed w_m = m pi / L sqrt(E / rho).
//
// Cantilever of length L with tip load P: tip deflection
// P L^3 / (3 EI) + P L / (kappa G A) (bending plus uniform shear).

#include <cmath>

#include "flexcrank/fe/beam_section.h"

namespace flexcrank::analytic {

inline double timoshenko_pinned_bending(const fe::BeamSection& s, double L, int m) {
  const double k = m * M_PI / L, k2 = k * k;
  const double a = s.rhoA() * s.rhoI();
  const double b = -(s.rhoA() * (s.EI() * k2 + s.kGA()) + s.rhoI() * s.kGA() * k2);
  const double c = s.kGA() * k2 * s.EI() * k2;  // kGA k^2 (EI k^2 + kGA) - (kGA k)^2
  // Lower root, written to avoid cancellation: w2 = 2c / (-b + sqrt(b^2 - 4ac)).
  return std::sqrt(2 * c / (-b + std::sqrt(b * b - 4 * a * c)));
}

inline double axial_fixed_free(double E, double rho, double L, int m) {
  return (2 * m - 1) * M_PI / (2 * L) * std::sqrt(E / rho);
}

inline double axial_fixed_fixed(double E, double rho, double L, int m) {
  return m * M_PI / L * std::sqrt(E / rho);
}

inline double cantilever_tip_deflection(const fe::BeamSection& s, double L, double P) {
  return P * L * L * L / (3 * s.EI()) + P * L / s.kGA();
}

}  // namespace flexcrank::analytic
