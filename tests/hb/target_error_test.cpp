// hb::choose_for_target_error and hb::target_cases: the chosen model meets
// its budget against a converged answer; the cases are the grid asked for.
#include <cmath>

#include <gtest/gtest.h>

#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/hb/target_error.h"
#include "flexcrank/model/model_loader.h"
#include "support/bundled_models.h"

namespace flexcrank::hb {
namespace {

using mechanism::Kinematics;

model::MechanismSpec seed() {
  return flexcrank::testing::bundled();
}

// psi_1's per-harmonic amplitudes (the measure the choice uses).
Eigen::VectorXd psi1(const model::MechanismSpec& s, int H) {
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const HbResult r = HarmonicBalance(m, Kinematics::exact, H).solve(s.Omega);
  EXPECT_EQ(r.status, HbStatus::ok);
  return r.solution.harmonic_amplitudes().col(r.solution.find("psi_1"));
}

TEST(TargetError, ChosenModelMeetsTheBudgetAgainstAConvergedAnswer) {
  const model::MechanismSpec s = seed();
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  for (double tolerance : {1e-3, 1e-5}) {
    const TargetChoice c = choose_for_target_error(model::make_section(s), m.kinematics(), m.options(), s.Omega,
                                                   Kinematics::exact, tolerance);
    ASSERT_TRUE(c.met) << tolerance;
    EXPECT_LE(c.discretization_error + c.reduction_error, tolerance / 2 + 1e-15);
    EXPECT_LE(c.truncation_error, tolerance / 2);
    // The answer of the chosen model against 64 elements, H = 24 (converged
    // far below the budgets: the mesh error falls like n^-4, see docs).
    model::MechanismSpec chosen = s, fine = s;
    chosen.elements = c.elements;
    chosen.modes = c.modes;
    fine.elements = 64;
    const Eigen::VectorXd a = psi1(chosen, c.harmonics), b = psi1(fine, 24);
    const double err = (a - b.head(a.size())).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
    EXPECT_LT(err, tolerance) << "n = " << c.elements << ", H = " << c.harmonics << ", modes " << c.modes;
  }
}

TEST(TargetError, CasesAreLambdaThenEndThenSpeed) {
  const model::MechanismSpec s = seed();
  const mechanism::PeriodicModel m = model::make_periodic_model(s);
  const std::vector<TargetCase> cases = target_cases(m.kinematics(), m.options(), {50, 100}, {0.1, 0.3},
                                                     {fe::BoundaryCondition::slider, fe::BoundaryCondition::pinned});
  ASSERT_EQ(cases.size(), 8u);
  EXPECT_DOUBLE_EQ(cases[0].kinematics.lambda(), 0.1);
  EXPECT_EQ(cases[0].options.bc, fe::BoundaryCondition::slider);
  EXPECT_EQ(cases[1].Omega, 100);
  EXPECT_EQ(cases[2].options.bc, fe::BoundaryCondition::pinned);
  EXPECT_DOUBLE_EQ(cases[7].kinematics.lambda(), 0.3);
  EXPECT_EQ(cases[7].kinematics.L(), s.L);
  EXPECT_EQ(cases[7].options.rayleigh_beta, s.rayleigh_beta);
  // Empty lists: the base's own crank ratio and end.
  const std::vector<TargetCase> own = target_cases(m.kinematics(), m.options(), {100}, {}, {});
  ASSERT_EQ(own.size(), 1u);
  EXPECT_EQ(own[0].kinematics.r(), s.r);
  EXPECT_EQ(own[0].options.bc, s.bc);
  EXPECT_THROW(choose_for_target_error(model::make_section(s), {}, Kinematics::exact, 1e-3), std::invalid_argument);
}

}  // namespace
}  // namespace flexcrank::hb
