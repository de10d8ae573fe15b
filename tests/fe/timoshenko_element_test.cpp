// Element-level checks of the Timoshenko element (plugin/fe).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "analytic/timoshenko_beam.h"
#include "flexcrank/fe/rod_mesh.h"
#include "flexcrank/fe/timoshenko_element.h"

namespace flexcrank::fe {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// The seed's strip (docs/model.md defaults).
BeamSection seed_section() {
  return BeamSection(2.0684e11, 0.3, 0.85, 7747.96, 1.6129e-4, 1.35492e-10);
}

// Tip deflection of a one-element cantilever clamped at node 1 under a tip
// load P on v2: solve the 3x3 system of (u2, v2, psi2).
double one_element_cantilever(const BeamSection& s, double L, double P) {
  const TimoshenkoElement e(s, L);
  const Eigen::Matrix3d K = e.stiffness().bottomRightCorner<3, 3>();
  const Eigen::Vector3d f(0, P, 0);
  return K.fullPivLu().solve(f)(1);
}

TEST(TimoshenkoElement, CantileverTipDeflectionIsExact) {
  // The interdependent interpolation is the exact static solution, so one
  // element reproduces P L^3 / (3 EI) + P L / (kappa G A). Tolerance: rounding
  // of the 3x3 solve, amplified by the condition number of K (~ L^2 kGA / EI).
  for (double L : {0.01, 0.254, 3.0}) {
    const BeamSection s = seed_section();
    const double exact = analytic::cantilever_tip_deflection(s, L, 1.0);
    const TimoshenkoElement e(s, L);
    const Eigen::Matrix3d K = e.stiffness().bottomRightCorner<3, 3>();
    const double cond = K.norm() * K.inverse().norm();
    EXPECT_NEAR(one_element_cantilever(s, L, 1.0), exact, 10 * kEps * cond * exact) << "L = " << L;
  }
}

TEST(TimoshenkoElement, ThinLimitIsEulerBernoulliWithoutShearLocking) {
  // As Phi = 12 EI / (kGA l^2) -> 0 the deflection tends to the Euler-Bernoulli
  // P L^3 / (3 EI); the relative excess is exactly Phi / 4 (the shear part).
  // A locking element would instead tend to zero deflection.
  const BeamSection s = seed_section();
  for (double L : {0.1, 1.0, 10.0, 100.0}) {
    const TimoshenkoElement e(s, L);
    const double eb = L * L * L / (3 * s.EI());
    const double ratio = one_element_cantilever(s, L, 1.0) / eb;
    EXPECT_NEAR(ratio - 1.0, e.Phi() / 4, 1e-9 * ratio) << "L = " << L;
  }
  EXPECT_LT(TimoshenkoElement(s, 100.0).Phi(), 1e-8);
}

TEST(TimoshenkoElement, StiffnessHasExactlyTheRigidBodyNullSpace) {
  const BeamSection s = seed_section();
  const double l = 0.0635;
  const TimoshenkoElement e(s, l);
  const Mat6& K = e.stiffness();
  EXPECT_EQ((K - K.transpose()).cwiseAbs().maxCoeff(), 0.0);
  // Rigid modes of the linear planar beam: axial and transverse translation,
  // small rotation (v = theta x, psi = theta).
  Eigen::Matrix<double, 6, 3> R;
  R << 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 0, 0, 1, l, 0, 0, 1;
  // Rounding of K R relative to |K| |R| (each entry a short sum).
  EXPECT_LT((K * R).norm(), 100 * kEps * K.norm() * R.norm());
  // Exactly three zero eigenvalues: the other three are far above rounding.
  Eigen::SelfAdjointEigenSolver<Mat6> es(K);
  const Eigen::Matrix<double, 6, 1> ev = es.eigenvalues();
  const double scale = ev.cwiseAbs().maxCoeff();
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(ev(i)), 100 * kEps * scale);
  for (int i = 3; i < 6; ++i) EXPECT_GT(ev(i), 1e-8 * scale);
}

TEST(TimoshenkoElement, MassIsSymmetricPositiveDefiniteWithTotalRhoAl) {
  const BeamSection s = seed_section();
  const double l = 0.0635;
  const TimoshenkoElement e(s, l);
  for (const ElementInertia* in : {&e.consistent_inertia(), &e.lumped_inertia()}) {
    const Mat6& M = in->mass;
    EXPECT_EQ((M - M.transpose()).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(Eigen::LLT<Mat6>(M).info(), Eigen::Success);
    Vec6 ux, vy;
    ux << 1, 0, 0, 1, 0, 0;
    vy << 0, 1, 0, 0, 1, 0;
    // Rigid translation carries the whole mass (Gauss quadrature exact).
    EXPECT_NEAR(ux.dot(M * ux), s.rhoA() * l, 10 * kEps * s.rhoA() * l);
    EXPECT_NEAR(vy.dot(M * vy), s.rhoA() * l, 10 * kEps * s.rhoA() * l);
    EXPECT_NEAR(ux.dot(in->f_u), s.rhoA() * l, 10 * kEps * s.rhoA() * l);
    // First moment of mass about node 1: rhoA l^2 / 2.
    EXPECT_NEAR(ux.dot(in->g_u), s.rhoA() * l * l / 2, 10 * kEps * s.rhoA() * l * l);
    // The skew coupling is skew.
    EXPECT_EQ((in->skew + in->skew.transpose()).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(TimoshenkoElement, ShapeFunctionsInterpolateNodalValues) {
  const TimoshenkoElement e(seed_section(), 0.0635);
  const ElementShape a = e.shape(0.0), b = e.shape(1.0);
  const Row6 I1u = (Row6() << 1, 0, 0, 0, 0, 0).finished();
  EXPECT_LT((a.Nu - I1u).norm(), 1e-15);
  EXPECT_LT((a.Nv - (Row6() << 0, 1, 0, 0, 0, 0).finished()).norm(), 1e-15);
  EXPECT_LT((a.Npsi - (Row6() << 0, 0, 1, 0, 0, 0).finished()).norm(), 1e-15);
  EXPECT_LT((b.Nv - (Row6() << 0, 0, 0, 0, 1, 0).finished()).norm(), 1e-15);
  EXPECT_LT((b.Npsi - (Row6() << 0, 0, 0, 0, 0, 1).finished()).norm(), 1e-15);
}

TEST(BeamSection, RefusesInvalidParameters) {
  EXPECT_THROW(BeamSection(-1, 0.3, 0.85, 1, 1, 1), std::invalid_argument);
  EXPECT_THROW(BeamSection(1, 0.5, 0.85, 1, 1, 1), std::invalid_argument);
  EXPECT_THROW(BeamSection(1, 0.3, 0.0, 1, 1, 1), std::invalid_argument);
  EXPECT_THROW(BeamSection(1, 0.3, 0.85, NAN, 1, 1), std::invalid_argument);
  EXPECT_DOUBLE_EQ(BeamSection(2.6, 0.3, 0.85, 1, 1, 1).G(), 1.0);
}

}  // namespace
}  // namespace flexcrank::fe
