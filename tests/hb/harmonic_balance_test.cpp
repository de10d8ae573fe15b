// Harmonic balance against direct time integration of the same periodic ODE,
// convergence in H, the linearisation error, and singular systems.
#include <cmath>

#include <gtest/gtest.h>

#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/hb/radau.h"
#include "flexcrank/hb/steady_state.h"
#include "flexcrank/model/model_loader.h"
#include "support/bundled_models.h"
#include "support/resonance.h"

namespace flexcrank::hb {
namespace {

using mechanism::Kinematics;

model::MechanismSpec seed(bool light = false) {
  return flexcrank::testing::bundled(light ? "fung_chen_1997_light.urdf" : "fung_chen_1997.urdf");
}

double max_rel_diff(const PeriodicSolution& a, const PeriodicSolution& b) {
  return (a.coefficients - b.coefficients).cwiseAbs().maxCoeff() / b.coefficients.cwiseAbs().maxCoeff();
}

struct TimeCase {
  Kinematics kinematics;
  bool geometric, light;
  double lambda;
  int H;  // harmonics used by HB (stated per case: lambda = 0.5 needs more than 8)
  fe::BoundaryCondition bc;
};

class AgainstTimeIntegration : public ::testing::TestWithParam<TimeCase> {};

TEST_P(AgainstTimeIntegration, AgreesBetterThan1e8) {
  const TimeCase c = GetParam();
  model::MechanismSpec s = seed(c.light);
  s.geometric_stiffness = c.geometric;
  s.r = c.lambda * s.L;
  s.bc = c.bc;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const HarmonicBalance hb(m, c.kinematics, c.H);
  const HbResult r = hb.solve(s.Omega);
  ASSERT_EQ(r.status, HbStatus::ok);
  // Reference: exact shooting with L-stable Radau IIA (order 5); its own
  // error is measured by halving the step and must be far below 1e-8.
  const mechanism::PeriodicModelAtSpeed sys(m, s.Omega, c.kinematics);
  const PeriodicSolution td = time_domain_steady_state(sys, 2000, c.H, m.dofs().names);
  const PeriodicSolution td2 = time_domain_steady_state(sys, 4000, c.H, m.dofs().names);
  ASSERT_LT(max_rel_diff(td, td2), 1e-10);
  EXPECT_LT(max_rel_diff(r.solution, td2), 1e-8) << r.method;
}

INSTANTIATE_TEST_SUITE_P(
    KinematicsAndGeometricStiffness, AgainstTimeIntegration,
    ::testing::Values(TimeCase{Kinematics::exact, false, false, 0.2, 16, fe::BoundaryCondition::slider},
                      TimeCase{Kinematics::exact, true, true, 0.2, 16, fe::BoundaryCondition::slider},
                      TimeCase{Kinematics::linear, false, false, 0.2, 12, fe::BoundaryCondition::slider},
                      TimeCase{Kinematics::linear, true, true, 0.2, 12, fe::BoundaryCondition::slider},
                      TimeCase{Kinematics::exact, false, true, 0.5, 24, fe::BoundaryCondition::slider},
                      TimeCase{Kinematics::exact, true, false, 0.5, 24, fe::BoundaryCondition::pinned},
                      TimeCase{Kinematics::linear, false, true, 0.5, 24, fe::BoundaryCondition::pinned}));

TEST(HarmonicBalance, ConvergesGeometricallyInHarmonics) {
  // At lambda = 0.5 the truncation error falls like rho^H, rho = 0.268: H = 8
  // is not enough for 1e-8, H = 24 is.
  model::MechanismSpec s = seed();
  s.r = 0.5 * s.L;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const PeriodicSolution ref = HarmonicBalance(m, Kinematics::exact, 40).solve(s.Omega).solution;
  auto error = [&](int H) {
    const PeriodicSolution x = HarmonicBalance(m, Kinematics::exact, H).solve(s.Omega).solution;
    // Compare the common harmonics and count the dropped ones as error.
    PeriodicSolution r = ref;
    r.harmonics = H;
    r.coefficients = ref.coefficients.topRows(2 * H + 1);
    const double dropped = ref.coefficients.bottomRows(2 * (40 - H)).cwiseAbs().maxCoeff();
    return std::max(max_rel_diff(x, r), dropped / ref.coefficients.cwiseAbs().maxCoeff());
  };
  EXPECT_GT(error(8), 1e-8);
  EXPECT_LT(error(24), 1e-10);
  // Measured rate against rho: slope of log(error) over H = 6..18.
  const double rho = coefficient_decay_rate(0.5);
  const double slope = std::log(error(18) / error(6)) / 12.0;
  EXPECT_NEAR(slope / std::log(rho), 1.0, 0.3);
}

TEST(HarmonicBalance, LinearMinusExactHalvesWithLambda) {
  // docs/model.md: the linearisation error is O(lambda) relative.
  model::MechanismSpec s = seed();
  std::vector<double> d;
  for (double lambda : {0.04, 0.02, 0.01}) {
    s.r = lambda * s.L;
    const mechanism::PeriodicModel m = model::make_periodic_model(s);
    const PeriodicSolution e = HarmonicBalance(m, Kinematics::exact, 8).solve(100).solution;
    const PeriodicSolution l = HarmonicBalance(m, Kinematics::linear, 8).solve(100).solution;
    d.push_back((l.coefficients - e.coefficients).norm() / e.coefficients.norm());
  }
  EXPECT_GT(d[0] / d[1], 1.7);
  EXPECT_LT(d[0] / d[1], 2.2);
  EXPECT_GT(d[1] / d[2], 1.7);
  EXPECT_LT(d[1] / d[2], 2.2);
}

TEST(HarmonicBalance, DefaultHarmonicsMeetTheTruncationTolerance) {
  for (double lambda : {0.01, 0.2, 0.5, 0.8}) {
    const int H = default_harmonics(lambda);
    const double rho = coefficient_decay_rate(lambda);
    EXPECT_LE(std::pow(rho, H + 1), kDefaultHarmonicTolerance);
    if (H > 2) {
      EXPECT_GT(std::pow(rho, H), kDefaultHarmonicTolerance);
    }
  }
  EXPECT_EQ(default_harmonics(0.2), 12);
  EXPECT_EQ(default_harmonics(0.95), 64);  // clamped: rho = 0.72
}

TEST(HarmonicBalance, UndampedResonanceIsReportedSingular) {
  // No damping, pinned end: the Galerkin matrix is singular where a harmonic
  // of the crank speed meets a (modulated) natural frequency; locate it near
  // the first bending frequency (tests/support/resonance.h).
  model::MechanismSpec s = seed();
  s.rayleigh_alpha = s.rayleigh_beta = 0;
  s.bc = fe::BoundaryCondition::pinned;
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const HarmonicBalance hb(m, Kinematics::linear, 4);
  const double b = testing::find_resonance(hb, m.natural_frequencies()(0));
  const HbResult r = hb.solve(b);
  EXPECT_EQ(r.status, HbStatus::singular) << "Omega* = " << b << ", rcond " << r.rcond;
  EXPECT_LT(r.rcond, HarmonicBalance::kSingularRcond);
  // Slightly off the resonance the answer exists (and is large).
  EXPECT_EQ(hb.solve(b * (1 + 1e-6)).status, HbStatus::ok);
}

TEST(HarmonicBalance, RefusesInvalidArguments) {
  const mechanism::PeriodicModel m = model::make_periodic_model(seed());
  EXPECT_THROW(HarmonicBalance(m, Kinematics::exact, 0), std::invalid_argument);
  EXPECT_THROW(HarmonicBalance(m, Kinematics::exact, 65), std::invalid_argument);
  EXPECT_THROW(HarmonicBalance(m, Kinematics::exact, 4).solve(-1), std::invalid_argument);
}

}  // namespace
}  // namespace flexcrank::hb
