// Floquet multipliers: constant coefficients (closed form), a stiff decaying
// mode, the damped Mathieu equation's first tongue, and the mechanism.
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include "analytic/mathieu.h"

#include "flexcrank/hb/floquet.h"
#include "flexcrank/hb/radau.h"
#include "flexcrank/hb/steady_state.h"
#include "flexcrank/model/model_loader.h"

namespace flexcrank::hb {
namespace {

TEST(Floquet, ConstantCoefficientsGiveExpOfTheEigenvalues) {
  // x'' + c x' + k x = 0: mu = exp(s T), s^2 + c s + k = 0. Tolerance: the
  // step-doubling tolerance on max |mu| (1e-6).
  const double c = 0.1, k = 2.0;
  const analytic::Mathieu sys(k, 0.0, c);
  const FloquetResult f = floquet(sys);
  EXPECT_TRUE(f.converged);
  const std::complex<double> s = (-c + std::sqrt(std::complex<double>(c * c - 4 * k))) / 2.0;
  EXPECT_NEAR(f.max_multiplier, std::exp(s.real() * 2 * M_PI), 1e-6);
  EXPECT_NEAR(f.exponent, -c / 2, 1e-6);
  EXPECT_TRUE(f.stable);
}

TEST(Floquet, StiffDecayingModeHasZeroMultiplier) {
  // Overdamped: s1 = -k/c (slow), s2 ~ -c = -1e8 (stiff): exp(s2 T) = 0.
  // An L-stable propagator returns ~0 for it; the trapezoidal rule would
  // return ~ -1, an explicit RK4 step of T/64 would blow up.
  const double c = 1e8, k = 1e6;
  const analytic::Mathieu sys(k, 0.0, c);
  const FloquetResult f = floquet(sys);
  std::vector<double> m = {std::abs(f.multipliers(0)), std::abs(f.multipliers(1))};
  std::sort(m.begin(), m.end());
  EXPECT_LT(m[0], 1e-12);
  const double slow = -k / c;  // -0.01 (to 1e-14 relative)
  EXPECT_NEAR(m[1], std::exp(slow * 2 * M_PI), 1e-9);
}

TEST(Floquet, DampedMathieuFirstTongueBoundary) {
  // The boundary delta* from Hill's determinant (tests/analytic/mathieu.h):
  // |mu| = 1 there, > 1 inside the tongue, < 1 outside.
  const double eps = 0.4, c = 0.05;
  for (int sign : {+1, -1}) {
    const double d = analytic::mathieu_first_boundary(eps, c, sign);
    // Perturbation estimate (Nayfeh & Mook 5.4): 1/4 +- sqrt(eps^2 - c^2)/2
    // - eps^2/8, next term ~ eps^3/32 = 0.002.
    EXPECT_NEAR(d, 0.25 + sign * 0.5 * std::sqrt(eps * eps - c * c) - eps * eps / 8, 0.005);
    const FloquetResult on = floquet(analytic::Mathieu(d, eps, c));
    EXPECT_NEAR(on.max_multiplier, 1.0, 1e-5);
    const FloquetResult inside = floquet(analytic::Mathieu(d - sign * 0.01, eps, c));
    const FloquetResult outside = floquet(analytic::Mathieu(d + sign * 0.01, eps, c));
    EXPECT_FALSE(inside.stable) << inside.max_multiplier;
    EXPECT_TRUE(outside.stable) << outside.max_multiplier;
  }
}

model::MechanismSpec light() {
  return model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997_light.urdf");
}

TEST(Floquet, MechanismFundamentalDecaysAtItsModalDamping) {
  // Slow crank (Omega << omega_1): the slowest mode decays at about its
  // Rayleigh rate beta omega_1^2 / 2 (alpha = 0), weakly modulated.
  const model::MechanismSpec s = light();
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const double w1 = m.natural_frequencies()(0);
  const FloquetResult f =
      floquet(mechanism::PeriodicModelAtSpeed(m, s.Omega, mechanism::Kinematics::exact).homogeneous());
  EXPECT_TRUE(f.converged);
  EXPECT_NEAR(f.exponent / (-s.rayleigh_beta * w1 * w1 / 2), 1.0, 0.01);
}

TEST(Floquet, MonodromyWhoseRealSchurFailsStillGetsMultipliers) {
  // Eigen's real QR iteration did not converge on this monodromy matrix
  // under one compiler (found by a stability map; under another it does):
  // the complex Schur fallback answers. Reached here for sure by capping
  // the real iteration at one sweep: the fallback's multipliers are the
  // real solver's (their moduli, sorted, measured to 3e-6 of the largest,
  // the sensitivity of this non-normal matrix's eigenvalues; 1e-5 allowed),
  // and its largest agrees with the neighbouring speed's (no jump in max |mu|).
  model::MechanismSpec s = light();
  s.bc = fe::BoundaryCondition::pinned;
  s.r = 0.05 * s.L;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const double W = 100 * std::pow(200.0, 46 / 59.0);  // 6223.3 rad/s
  const mechanism::PeriodicModelAtSpeed sys(m, W, mechanism::Kinematics::exact);
  const int steps = default_floquet_steps(m, W);
  const Eigen::MatrixXd Phi = monodromy(sys.homogeneous(), steps);
  Eigen::EigenSolver<Eigen::MatrixXd> capped;
  capped.setMaxIterations(1);
  capped.compute(Phi, false);
  ASSERT_NE(capped.info(), Eigen::Success) << "one sweep converged: the cap no longer reaches the fallback";
  auto moduli = [](const Eigen::VectorXcd& mu) {
    std::vector<double> a(static_cast<size_t>(mu.size()));
    for (Eigen::Index i = 0; i < mu.size(); ++i) a[static_cast<size_t>(i)] = std::abs(mu(i));
    std::sort(a.begin(), a.end());
    return a;
  };
  const std::vector<double> fallback = moduli(monodromy_multipliers(Phi, 1));
  const std::vector<double> plain = moduli(monodromy_multipliers(Phi));
  ASSERT_EQ(fallback.size(), plain.size());
  for (size_t i = 0; i < plain.size(); ++i) EXPECT_NEAR(fallback[i], plain[i], 1e-5 * plain.back()) << i;
  const FloquetResult f = floquet(sys.homogeneous(), steps);
  EXPECT_TRUE(std::isfinite(f.max_multiplier));
  const mechanism::PeriodicModelAtSpeed near(m, W * 1.001, mechanism::Kinematics::exact);
  const FloquetResult g = floquet(near.homogeneous(), default_floquet_steps(m, W * 1.001));
  EXPECT_NEAR(f.max_multiplier / g.max_multiplier, 1.0, 0.05);
}

TEST(Floquet, DynamicBucklingIsFlaggedUnstable) {
  // Light damping, geometric stiffness on: above ~10^3 rad/s the rod's
  // inertial compression exceeds its Euler load over part of each turn
  // (docs/model.md). At 100 rad/s it is stable.
  model::MechanismSpec s = light();
  s.geometric_stiffness = true;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  SteadyStateOptions o;
  const HarmonicBalance hb(m, o.kinematics, 12);
  const SteadyState fast = solve_steady_state(hb, 1000, o);
  EXPECT_FALSE(fast.floquet.stable);
  EXPECT_GT(fast.floquet.max_multiplier, 2.0);
  EXPECT_TRUE(solve_steady_state(hb, 100, o).floquet.stable);
}

}  // namespace
}  // namespace flexcrank::hb
