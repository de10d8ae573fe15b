// Rigid slider-crank kinematics against finite differences.
#include <cmath>

#include <gtest/gtest.h>

#include "flexcrank/mechanism/slider_crank_kinematics.h"

namespace flexcrank::mechanism {
namespace {

// Central differences: error h^2 f'''/6 ~ 1e-8 for h = 1e-4 plus rounding
// eps / h ~ 1e-12.
constexpr double kH = 1e-4, kTol = 1e-7;

TEST(Kinematics, DerivativesMatchFiniteDifferences) {
  const SliderCrankKinematics k(0.127, 0.254);  // lambda = 0.5
  for (double th = 0.05; th < 2 * M_PI; th += 0.37) {
    const RigidMotion m = k.exact(th), p = k.exact(th + kH), q = k.exact(th - kH);
    EXPECT_NEAR(std::sin(m.phi) * k.L(), k.r() * std::sin(th), 1e-15);
    EXPECT_NEAR(m.phi1, (p.phi - q.phi) / (2 * kH), kTol);
    EXPECT_NEAR(m.phi2, (p.phi1 - q.phi1) / (2 * kH), kTol);
    EXPECT_NEAR(m.tau, std::tan(m.phi), 1e-15);
    EXPECT_NEAR(m.tau1, (p.tau - q.tau) / (2 * kH), kTol);
    EXPECT_NEAR(m.tau2, (p.tau1 - q.tau1) / (2 * kH), kTol);
    EXPECT_NEAR(m.x_B2, (p.x_B - 2 * m.x_B + q.x_B) / (kH * kH), 1e-5);
    // Acceleration of A = r (cos, sin)'' = -r (cos, sin), on e_i and e_j.
    const double ax = -k.r() * std::cos(th), ay = -k.r() * std::sin(th);
    EXPECT_NEAR(m.a_i, ax * std::cos(m.phi) - ay * std::sin(m.phi), 1e-15);
    EXPECT_NEAR(m.a_j, ax * std::sin(m.phi) + ay * std::cos(m.phi), 1e-15);
  }
}

TEST(Kinematics, FirstOrderIsLambdaTimesTheLambdaDerivative) {
  // f1(theta) = lambda df/dlambda at lambda = 0, L fixed. Negative lambda is
  // not a mechanism, so use the one-sided Richardson difference
  // (4 f(h) - f(2h)) / (2h) = f'(0) + O(h^2) (h = 1e-5: error ~ 1e-10).
  const double L = 0.254, lambda = 0.3, h = 1e-5;
  const SliderCrankKinematics k(lambda * L, L);
  const SliderCrankKinematics k1(h * L, L), k2(2 * h * L, L);
  for (double th = 0.1; th < 2 * M_PI; th += 0.5) {
    const RigidMotion f = k.first_order(th), a = k1.exact(th), b = k2.exact(th);
    auto d = [&](double fa, double fb) { return lambda * (4 * fa - fb) / (2 * h); };
    EXPECT_NEAR(f.phi, d(a.phi, b.phi), 1e-9);
    EXPECT_NEAR(f.phi1, d(a.phi1, b.phi1), 1e-9);
    EXPECT_NEAR(f.phi2, d(a.phi2, b.phi2), 1e-9);
    EXPECT_NEAR(f.tau, d(a.tau, b.tau), 1e-9);
    EXPECT_NEAR(f.tau1, d(a.tau1, b.tau1), 1e-9);
    EXPECT_NEAR(f.tau2, d(a.tau2, b.tau2), 1e-9);
    EXPECT_NEAR(f.a_i, d(a.a_i, b.a_i), 1e-9);
    EXPECT_NEAR(f.a_j, d(a.a_j, b.a_j), 1e-9);
    // x_B2 = -r cos(theta) + O(lambda^2) (its lambda = 0 value is 0).
    EXPECT_NEAR(f.x_B2, d(a.x_B2, b.x_B2), 1e-9);
  }
}

TEST(Kinematics, RefusesImpossibleGeometry) {
  EXPECT_THROW(SliderCrankKinematics(0.3, 0.254), std::invalid_argument);
  EXPECT_THROW(SliderCrankKinematics(0.0, 0.254), std::invalid_argument);
  EXPECT_THROW(SliderCrankKinematics(0.1, -1), std::invalid_argument);
}

}  // namespace
}  // namespace flexcrank::mechanism
