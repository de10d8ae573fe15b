// simbody::run_corotational and summarize_revolution: revolutions counted
// where the crank angle passes 2 pi k, the settled speed of a torque-driven
// crank, the energy ledger, failures reported as statuses.
#include <cmath>

#include <gtest/gtest.h>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/simbody/corotational_run.h"

namespace flexcrank::simbody {
namespace {

model::MechanismSpec load(const char* file) {
  return model::load_model(std::string(FLEXCRANK_MODELS_DIR) + file);
}

TEST(CorotationalRun, PrescribedSpeedRunsTheRevolutionsAsked) {
  const model::MechanismSpec spec = load("/fung_chen_1997.urdf");
  const CorotationalSliderCrank m(model::make_section(spec), corotational_options(spec));
  CorotationalRunOptions o;
  o.periods = 2;
  o.samples = 64;
  const CorotationalRun run = run_corotational(m, o);
  ASSERT_EQ(run.status, CorotationalRun::Status::ok);
  EXPECT_EQ(run.revolutions, 2);
  // theta = Omega t exactly (Motion::Steady), so the interpolated ends of a
  // revolution are exact but for rounding: the mean speed is Omega.
  EXPECT_NEAR(run.mean_speed, spec.Omega, 1e-9 * spec.Omega);
  EXPECT_NEAR(run.previous_mean_speed, spec.Omega, 1e-9 * spec.Omega);
  // 64 samples per revolution; the one at theta = 2 pi k itself may fall on
  // either side.
  EXPECT_GE(run.last_revolution.size(), 63u);
  EXPECT_LE(run.last_revolution.size(), 65u);
  for (const auto& x : run.last_revolution) {
    EXPECT_GE(x.theta, 2 * M_PI * (1 - 1e-12));
    EXPECT_LE(x.theta, 4 * M_PI * (1 + 1e-12));
  }
  // The energy balance to the integrator's accuracy: CPodes' 1e-8 is a
  // local error per step, so the residual grows with the steps and states
  // (measured 1.4e-6 of the gross work with the 3-node element's 9 node
  // bodies, 9.4e-7 with the 2-node element's 5): asserted 1e-5.
  EXPECT_GT(run.gross_work, 0);
  EXPECT_LT(run.energy_balance_residual, 1e-5 * run.gross_work);
}

TEST(CorotationalRun, TorqueDrivenCrankRunsUntilItsMeanSpeedSettles) {
  const model::MechanismSpec spec = load("/fung_chen_1997_compressor.urdf");
  ASSERT_TRUE(spec.motor.torque_driven);
  const CorotationalSliderCrank m(model::make_section(spec), corotational_options(spec));
  CorotationalRunOptions o;
  o.until_settled = true;
  o.tolerance = 1e-5;
  const CorotationalRun run = run_corotational(m, o);
  ASSERT_EQ(run.status, CorotationalRun::Status::ok);
  EXPECT_GE(run.revolutions, 2);
  EXPECT_LE(std::abs(run.mean_speed - run.previous_mean_speed), o.tolerance * run.mean_speed);
  // Too few revolutions allowed: reported, not thrown.
  o.max_periods = 1;
  o.tolerance = 1e-12;
  EXPECT_EQ(run_corotational(m, o).status, CorotationalRun::Status::not_settled);
}

TEST(CorotationalRun, CpuLimitIsAStatusAndBadOptionsThrow) {
  const model::MechanismSpec spec = load("/fung_chen_1997.urdf");
  const CorotationalSliderCrank m(model::make_section(spec), corotational_options(spec));
  CorotationalRunOptions o;
  o.periods = 100000;
  o.max_cpu_s = 1e-3;
  EXPECT_EQ(run_corotational(m, o).status, CorotationalRun::Status::cpu_limit);
  o.samples = 1;
  EXPECT_THROW(run_corotational(m, o), std::invalid_argument);
}

TEST(CorotationalRun, SummaryTakesExtremesAndMeans) {
  CorotationalSliderCrank::Sample a{}, b{};
  a.omega = 99;
  b.omega = 101;
  a.crank_torque = -1;
  b.crank_torque = 3;
  a.reaction_A = SimTK::Vec2(3, 4);
  b.reaction_B = SimTK::Vec2(0, -2);
  a.normal_force = -7;
  a.resultants = {{10, -2, 0.5, -0.25}};
  b.resultants = {{-20, 1, 0.1, 0.75}};
  a.peak_stress = 5;
  a.theta = 1;
  a.peak_element = 1;
  b.peak_stress = 6;
  b.theta = 2;
  b.peak_element = 2;
  const RevolutionSummary s = summarize_revolution({a, b});
  EXPECT_EQ(s.speed_min, 99);
  EXPECT_EQ(s.speed_max, 101);
  EXPECT_EQ(s.torque_mean, 1);
  EXPECT_EQ(s.torque_peak, 3);
  EXPECT_EQ(s.reaction_A_max, 5);
  EXPECT_EQ(s.reaction_B_max, 2);
  EXPECT_EQ(s.guide_normal_max, 7);
  EXPECT_EQ(s.axial_max, 20);
  EXPECT_EQ(s.shear_max, 2);
  EXPECT_EQ(s.moment_max, 0.75);
  EXPECT_EQ(s.peak_stress, 6);
  EXPECT_EQ(s.peak_stress_theta, 2);
  EXPECT_EQ(s.peak_stress_element, 2);
  EXPECT_THROW(summarize_revolution({}), std::invalid_argument);
}

}  // namespace
}  // namespace flexcrank::simbody
