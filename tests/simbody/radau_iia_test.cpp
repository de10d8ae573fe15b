// simbody::RadauIIA: fifth order and L-stability on an oscillator whose
// solution is known, a period's Newton matrices made once and kept, the
// systems and options it refuses; and on the corotational slider-crank and
// the compressor, the same steady state as CPodes far below generalized-
// alpha's error at a quarter of its steps.
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/corotational_run.h"
#include "flexcrank/simbody/planar_mechanism.h"
#include "flexcrank/simbody/planar_slider_crank.h"
#include "flexcrank/simbody/radau_iia.h"
#include "support/bundled_models.h"
#include "support/fixed_step_systems.h"

namespace flexcrank::simbody {
namespace {

using testing::bundled_text;
using testing::Oscillator;

// Converged Newton iterations (a linear system: the error is the method's).
RadauOptions converged() {
  RadauOptions o;
  o.fixed_iterations = 0;
  o.position_tolerance = 1e-14;
  return o;
}

TEST(RadauIIA, IsFifthOrderOnAnOscillator) {
  // Halving the step divides the error by 2^5 = 32 up to the next term,
  // (w h)^2 ~ 0.1 relative at 20 steps a period; asserted 28 .. 36
  // (measured 31.5 and 31.9).
  const Oscillator osc;
  const RadauOptions o = converged();
  RadauIIA a(osc.system, o), b(osc.system, o), c(osc.system, o);
  const double e1 = osc.error_after_a_period(a, 20), e2 = osc.error_after_a_period(b, 40),
               e3 = osc.error_after_a_period(c, 80);
  std::printf("  errors at 20, 40, 80 steps a period: %.3g %.3g %.3g (ratios %.2f %.2f)\n", e1, e2, e3, e1 / e2,
              e2 / e3);
  for (const double ratio : {e1 / e2, e2 / e3}) {
    EXPECT_GT(ratio, 28);
    EXPECT_LT(ratio, 36);
  }
  EXPECT_LT(e2, 1e-6);
}

TEST(RadauIIA, DampsWhatItsStepCannotFollow) {
  // L-stable: a mode of w h = 1e4 keeps about 3 / (w h) of its amplitude a
  // step (R(z) -> -3 / z for Radau IIA of three stages), 3e-4; asserted
  // below 1e-3 after one step, where generalized-alpha without numerical
  // damping (rho_infinity = 1) keeps it all.
  const Oscillator stiff(800e8);  // w = 2e5 rad/s
  const double h = 1e4 / stiff.w();
  RadauIIA radau(stiff.system, converged());
  radau.initialize(stiff.start());
  ASSERT_TRUE(radau.step(h)) << radau.message();
  const SimTK::State& s = radau.state();
  const double amplitude = std::hypot(stiff.body.getOneQ(s, 0), stiff.body.getOneU(s, 0) / stiff.w());
  std::printf("  amplitude after one step at w h = 1e4: %.3g\n", amplitude);
  EXPECT_LT(amplitude, 1e-3);
}

TEST(RadauIIA, KeepsEachStepsNewtonMatrixForTheNextPeriods) {
  // With the steps repeating every 40, each of them makes its matrix in the
  // first period and keeps it through the next two: 40 Jacobians in 3
  // periods, the same answer as one matrix kept throughout (a linear
  // system's Jacobian does not change: asserted to 1e-12).
  const Oscillator osc;
  RadauOptions o;
  o.period_steps = 40;
  RadauIIA per_step(osc.system, o);
  per_step.initialize(osc.start());
  ASSERT_TRUE(per_step.step_to(3 * osc.period(), osc.period() / 40)) << per_step.message();
  EXPECT_EQ(per_step.stats().steps, 120);
  EXPECT_EQ(per_step.stats().jacobians, 40);
  o.period_steps = 0;
  RadauIIA one(osc.system, o);
  one.initialize(osc.start());
  ASSERT_TRUE(one.step_to(3 * osc.period(), osc.period() / 40)) << one.message();
  EXPECT_EQ(one.stats().jacobians, 1);
  EXPECT_NEAR(osc.body.getOneQ(per_step.state(), 0), osc.body.getOneQ(one.state(), 0), 1e-12);
  EXPECT_LT(osc.error(one), 1e-6);
}

TEST(RadauIIA, ConvergesInOneIterationFromTheLastPeriodsStages) {
  // At a periodic steady state each step of the period starts Newton from
  // its own stages of the period before (the lead), and one iteration ends
  // it: over periods 20-30 of the shaken pendulum (100 steps a period), at
  // most 1.1 iterations a step (measured 1.00; two without the lead), so at
  // most 3.3 realizations a step against 6. Where the lead's corrections
  // vanish the collocation equations hold, so the state is the one of two
  // iterations a step from the extrapolation: asserted within one Newton
  // tolerance, 1e-10 rad (what one iteration leaves is at most 0.03 of
  // it), measured 7e-16.
  const testing::ShakenPendulum p;
  RadauOptions o;
  o.period_steps = 100;
  o.position_tolerance = 1e-10;
  auto run = [&](bool lead, FixedStepStats& last) {
    o.period_lead = lead;
    RadauIIA radau(p.system, o);
    radau.initialize(p.start());
    EXPECT_TRUE(radau.step_to(20 * p.period(), p.period() / 100)) << radau.message();
    const FixedStepStats before = radau.stats();
    EXPECT_TRUE(radau.step_to(30 * p.period(), p.period() / 100)) << radau.message();
    last = radau.stats();
    last.steps -= before.steps;
    last.iterations -= before.iterations;
    last.realizations -= before.realizations;
    return p.bob.getOneQ(radau.state(), 0);
  };
  FixedStepStats with, without;
  const double q_with = run(true, with), q_without = run(false, without);
  const double per_step = static_cast<double>(with.iterations) / with.steps;
  std::printf("  periods 20-30: %.3f iterations a step from the lead, %.3f without; angle difference %.3g rad\n",
              per_step, static_cast<double>(without.iterations) / without.steps, q_with - q_without);
  EXPECT_EQ(with.steps, 1000);
  EXPECT_LE(per_step, 1.1);
  EXPECT_EQ(without.iterations, 2 * without.steps);
  EXPECT_LE(with.realizations, 3.3 * with.steps);
  EXPECT_NEAR(q_with, q_without, o.position_tolerance);
  EXPECT_GT(std::abs(q_with), 0.01);  // swinging, not at rest
}

TEST(RadauIIA, RefusesWhatItCannotIntegrate) {
  // A ball joint's quaternion: 4 q for 3 u.
  const testing::BallJoint ball;
  const SimTK::MultibodySystem& system = ball.system;
  RadauIIA radau(system);
  EXPECT_THROW(radau.initialize(system.getDefaultState()), std::invalid_argument);
  RadauOptions bad;
  bad.max_contraction = 1.5;
  EXPECT_THROW(RadauIIA(system, bad), std::invalid_argument);
  // A period's matrices over the budget: refused with both sizes named.
  const Oscillator osc;
  RadauOptions big;
  big.period_steps = 1000;
  big.max_matrix_bytes = 1000;
  RadauIIA over(osc.system, big);
  try {
    over.initialize(osc.start());
    ADD_FAILURE() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1000 steps at 1 free speeds"), std::string::npos) << e.what();
  }
  RadauIIA good(osc.system);
  good.initialize(osc.start());
  EXPECT_THROW(good.step(0), std::invalid_argument);
}

// The seed's rod, lightly damped, on `elements` elements.
model::MechanismSpec light_spec(int elements) {
  model::MechanismSpec spec = testing::lightly_damped(testing::bundled());
  spec.elements = elements;
  return spec;
}

// The slider-crank's steady state by shooting: CPodes at 1e-10 to 1e-7, or
// a fixed-step method at `steps` a revolution to 1e-9.
CorotationalRun shoot(const PlanarSliderCrank& m, CorotationalIntegrator method, int steps) {
  CorotationalRunOptions o;
  o.steady = CorotationalSteady::shooting;
  o.samples = 50;
  o.tolerance = steps > 0 ? 1e-9 : 1e-7;
  o.integration.method = method;
  if (steps > 0) o.integration.steps_per_period = steps;
  return run_corotational(m, o);
}

TEST(RadauIIA, SlidercranksSteadyStateIsCPodesFarBelowGeneralizedAlphasError) {
  // The lightly damped rod on 2 two-node elements: Radau IIA at 200 steps
  // a revolution against CPodes' steady state (its error ~1e-7 of the
  // deformation) is within 1e-6 (measured 1.2e-7, CPodes' own error),
  // where generalized-alpha at 800 steps errs 1e-5 (measured): the fifth
  // order's error at a quarter of the steps is CPodes'.
  const PlanarSliderCrank m(model::planar_slider_crank(light_spec(2), "slider_crank", true));
  const CorotationalRun ref = shoot(m, CorotationalIntegrator::cpodes, 0);
  const CorotationalRun radau = shoot(m, CorotationalIntegrator::radau, 200);
  const CorotationalRun alpha = shoot(m, CorotationalIntegrator::generalized_alpha, 800);
  for (const CorotationalRun* r : {&ref, &radau, &alpha}) {
    ASSERT_EQ(r->status, CorotationalRun::Status::ok) << r->message;
  }
  const double e_radau = revolution_difference(ref.last_revolution, radau.last_revolution, false);
  const double e_alpha = revolution_difference(ref.last_revolution, alpha.last_revolution, false);
  std::printf("  steady-state error: Radau IIA 200 steps %.3g, generalized-alpha 800 steps %.3g\n", e_radau, e_alpha);
  EXPECT_LT(e_radau, 1e-6);
  EXPECT_LT(e_radau, 0.1 * e_alpha);
  EXPECT_LE(radau.steady_error_estimate, 1e-9);
  EXPECT_NEAR(radau.floquet_multiplier, ref.floquet_multiplier, 0.01);
}

TEST(RadauIIA, CompressorsSteadyStateByPeriods) {
  // The bundled compressor (a motor's turns, sampled in its angle): the
  // steps planned per sample interval keep their places in the angle, so a
  // step's matrix serves the same step of the next turns and the change
  // between turns falls to the tolerance (measured 27 turns at 100
  // samples a turn, as CPodes). The flywheel's mean speed is CPodes'
  // 96.67500 rad/s (measured within 2e-7 of it at 200 steps a turn; 1e-5
  // allowed, generalized-alpha's bound at 800 steps).
  const PlanarMechanism m(
      model::parse_planar_mechanism(bundled_text("fung_chen_1997_compressor"), "fung_chen_1997_compressor.urdf"));
  PlanarRunOptions o;
  o.integrator = kRadau;
  o.alpha.steps_per_period = kRadauSteps;
  o.samples = 100;
  const PlanarRun r = run_planar_steady(m, o, PlanarSteadyOptions{});
  std::printf("  %d turns, mean speed %.7f rad/s, %ld Jacobians\n", r.steady.periods, 2 * M_PI / r.steady.period,
              r.stats.jacobians);
  EXPECT_LE(r.steady.error_estimate, 1e-6);
  EXPECT_LE(r.steady.periods, 35);
  EXPECT_NEAR(2 * M_PI / r.steady.period, 96.67500, 1e-5 * 96.675);
  EXPECT_NEAR(r.steady.multiplier, 0.570, 0.06);
}

}  // namespace
}  // namespace flexcrank::simbody
