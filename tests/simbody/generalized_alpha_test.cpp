// simbody::GeneralizedAlpha: second order and the trapezoidal rule's energy
// on an oscillator whose solution is known, the systems it refuses, and on
// the corotational slider-crank: the same steady state as CPodes at second
// order in the step, and a revolution map smooth enough for shooting.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/corotational_run.h"
#include "flexcrank/simbody/generalized_alpha.h"
#include "flexcrank/simbody/planar_slider_crank.h"
#include "support/bundled_models.h"
#include "support/corotational_slider_crank.h"
#include "support/fixed_step_systems.h"

namespace flexcrank::simbody {
namespace {

using testing::Oscillator;

// The state's error at t = 5 T / 4, n steps a period, spectral radius rho.
double error_after_a_period(const Oscillator& osc, int n, double rho) {
  GeneralizedAlphaOptions o;
  o.rho_infinity = rho;
  o.position_tolerance = 1e-14;
  GeneralizedAlpha ga(osc.system, o);
  return osc.error_after_a_period(ga, n);
}

TEST(GeneralizedAlpha, IsSecondOrderOnAnOscillator) {
  // Halving the step quarters the error: the ratio is 4 up to the next
  // term, (w h)^2 ~ 1.6e-3 relative at 200 steps; asserted 3.8 .. 4.2.
  const Oscillator osc;
  for (const double rho : {0.0, 0.5, 0.8}) {
    const double e1 = error_after_a_period(osc, 200, rho), e2 = error_after_a_period(osc, 400, rho);
    EXPECT_GT(e1 / e2, 3.8) << rho;
    EXPECT_LT(e1 / e2, 4.2) << rho;
    EXPECT_LT(e1, 0.05) << rho;
  }
}

TEST(GeneralizedAlpha, WithoutNumericalDampingKeepsTheOscillatorsEnergy) {
  // rho_infinity = 1 is the trapezoidal rule, which conserves a linear
  // oscillator's energy exactly: what is left is Newton's tolerance and
  // rounding over 20 periods of 50 steps (asserted 1e-10 of the energy).
  const Oscillator osc;
  GeneralizedAlphaOptions o;
  o.rho_infinity = 1;
  o.position_tolerance = 1e-14;
  GeneralizedAlpha ga(osc.system, o);
  ga.initialize(osc.start());
  const double T = osc.period();
  ASSERT_TRUE(ga.step_to(20 * T, T / 50)) << ga.message();
  const SimTK::State& s = ga.state();
  const double x = osc.body.getOneQ(s, 0), v = osc.body.getOneU(s, 0);
  const double energy = 0.5 * osc.k * x * x + 0.5 * osc.m * v * v;
  EXPECT_NEAR(energy, 0.5 * osc.k, 1e-10 * 0.5 * osc.k);
  // With rho < 1 the same run loses energy (the numerical damping).
  o.rho_infinity = 0.5;
  GeneralizedAlpha damped(osc.system, o);
  damped.initialize(osc.start());
  ASSERT_TRUE(damped.step_to(20 * T, T / 50)) << damped.message();
  const double xd = osc.body.getOneQ(damped.state(), 0), vd = osc.body.getOneU(damped.state(), 0);
  EXPECT_LT(0.5 * osc.k * xd * xd + 0.5 * osc.m * vd * vd, 0.999 * 0.5 * osc.k);
}

TEST(GeneralizedAlpha, RefusesWhatItCannotIntegrate) {
  // A ball joint's quaternion: 4 q for 3 u.
  const testing::BallJoint ball;
  const SimTK::MultibodySystem& system = ball.system;
  GeneralizedAlpha ga(system);
  EXPECT_THROW(ga.initialize(system.getDefaultState()), std::invalid_argument);
  GeneralizedAlphaOptions bad;
  bad.rho_infinity = 1.5;
  EXPECT_THROW(GeneralizedAlpha(system, bad), std::invalid_argument);
  GeneralizedAlpha good(system);
  EXPECT_THROW(good.step(0), std::invalid_argument);
}

model::MechanismSpec seed_model() {
  return model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
}

// The seed's rod, lightly damped (beta 2e-5 s: the seed's 2e-3 s makes
// Newton contract slowly at these steps), on `elements` two-node elements.
model::MechanismSpec light_spec(int elements) {
  model::MechanismSpec spec = flexcrank::testing::lightly_damped(seed_model());
  spec.elements = elements;
  return spec;
}
CorotationalSliderCrankOptions light_rod() {
  CorotationalSliderCrankOptions mo = corotational_options(light_spec(2));
  mo.element = fe::CorotationalElementKind::two_node_lumped;
  return mo;
}
// The same as the planar slider-crank that `flexcrank corotational` runs.
model::PlanarMechanismSpec light_planar(int elements) {
  return model::planar_slider_crank(light_spec(elements), "slider_crank", true);
}

// Its steady state by shooting: CPodes at 1e-10 (steps = 0) to 1e-7 (its
// restarts' noise is above 1e-8 here), generalized-alpha to 1e-9.
CorotationalRun shoot(const PlanarSliderCrank& m, int steps) {
  CorotationalRunOptions o;
  o.steady = CorotationalSteady::shooting;
  o.samples = 50;
  o.tolerance = steps > 0 ? 1e-9 : 1e-7;
  if (steps > 0) {
    o.integration.method = CorotationalIntegrator::generalized_alpha;
    o.integration.steps_per_period = steps;
  }
  return run_corotational(m, o);
}

TEST(GeneralizedAlpha, ConvergesToCPodesSteadyStateAtSecondOrder) {
  // The steady state at 400 and 800 steps a revolution against CPodes
  // (its error ~1e-7 of the deformation, far below): at least second
  // order means the 800-step error is at most a third of the 400-to-800
  // change (e_400 >= 4 e_800); asserted below 0.45 of it. Measured: 1e-5
  // against a change of 5.6e-5 (e_400 / e_800 ~ 7: the steady state's
  // error falls faster than the method's order here).
  const PlanarSliderCrank m(light_planar(2));
  const CorotationalRun ref = shoot(m, 0), a = shoot(m, 400), b = shoot(m, 800);
  for (const CorotationalRun* r : {&ref, &a, &b}) ASSERT_EQ(r->status, CorotationalRun::Status::ok) << r->message;
  const double change = revolution_difference(a.last_revolution, b.last_revolution, false);
  const double error = revolution_difference(ref.last_revolution, b.last_revolution, false);
  std::printf("generalized-alpha, 800 steps: error %.3g, 400-to-800 change %.3g\n", error, change);
  EXPECT_LT(error, 0.45 * change);
  EXPECT_LT(error, 1e-4);
  // Shooting's monodromy by differences needs a revolution map that is a
  // smooth function of its start: fixed Newton iterations and Jacobians
  // at fixed steps give one, and the tolerance 1e-9 is met (an iteration
  // to a tolerance left noise near 1e-5, measured).
  for (const CorotationalRun* r : {&a, &b}) {
    EXPECT_LE(r->steady_error_estimate, 1e-9);
    EXPECT_GT(r->stats.jacobians, 0);
  }
}

TEST(GeneralizedAlpha, ShootingConvergesByNewtonAtFourElements) {
  // At 4 two-node elements the monodromy's revolutions must iterate Newton
  // to convergence: with the fixed two iterations of the other revolutions
  // a difference quotient sees their Newton error, and with the first
  // revolution's response as perturbation Newton's corrections grew
  // (1.2e-2, then 4.0e-2) and the revolutions that took over stalled near
  // 1e-6. Converged to 1e-3 of the tolerance, the corrections alone meet
  // 1e-8 (5 of them, measured), above the map's floor near 4e-9.
  const PlanarSliderCrank m(light_planar(4));
  CorotationalRunOptions o;
  o.steady = CorotationalSteady::shooting;
  o.samples = 50;
  o.tolerance = 1e-8;
  o.integration.method = CorotationalIntegrator::generalized_alpha;
  const CorotationalRun r = run_corotational(m, o);
  ASSERT_EQ(r.status, CorotationalRun::Status::ok) << r.message;
  std::printf("shooting at 4 elements: %d corrections, estimate %.3g, multiplier %.4f\n", r.newton_iterations,
              r.steady_error_estimate, r.floquet_multiplier);
  EXPECT_FALSE(r.polished);
  EXPECT_LE(r.steady_error_estimate, 1e-8);
}

TEST(GeneralizedAlpha, BandedJacobianIsTheDenseOnesAtFewerRealizations) {
  // The corotational rod's nodes as blocks, bandwidth 1 (2-node elements):
  // 2 x 9 + 1 realizations a Jacobian instead of 2 x 25 + 1 at n = 8, and
  // the same steps: the entries it leaves out are zero, so the two runs
  // differ by rounding in the Jacobian only (asserted 1e-9 of the rod's
  // length over 200 steps, Newton's tolerance 1e-13 L).
  CorotationalSliderCrankOptions mo = light_rod();
  mo.elements = 8;
  const CorotationalSliderCrank m(model::make_section(seed_model()), mo);
  const SimTK::State start = m.rest_state(0);
  GeneralizedAlphaOptions dense;
  dense.position_tolerance = 1e-13 * mo.L;
  dense.fixed_iterations = 2;
  dense.jacobian_interval = 50;
  GeneralizedAlphaOptions banded = dense;
  banded.blocks.assign(start.getNQ(), -1);
  for (int i = 0; i < m.rod().nodes(); ++i) {
    const SimTK::MobilizedBody& b = m.rod().node(i);
    for (int k = 0; k < b.getNumQ(start); ++k) banded.blocks[b.getFirstQIndex(start) + k] = i;
  }
  banded.bandwidth = 1;
  GeneralizedAlpha a(m.system(), dense), b(m.system(), banded);
  a.initialize(start);
  b.initialize(start);
  const double h = 2 * M_PI / mo.Omega / 800;
  for (int k = 0; k < 200; ++k) {
    ASSERT_TRUE(a.step(h)) << a.message();
    ASSERT_TRUE(b.step(h)) << b.message();
  }
  const SimTK::Vector& qa = a.state().getQ();
  const SimTK::Vector& qb = b.state().getQ();
  for (int i = 0; i < qa.size(); ++i) EXPECT_NEAR(qa[i], qb[i], 1e-9 * mo.L) << i;
  EXPECT_EQ(a.stats().jacobians, b.stats().jacobians);
  const long per_a = (a.stats().realizations - a.stats().iterations) / a.stats().jacobians;
  const long per_b = (b.stats().realizations - b.stats().iterations) / b.stats().jacobians;
  EXPECT_EQ(per_b, 2 * 9 + 1);
  EXPECT_EQ(per_a, 2 * 25 + 1);
}

}  // namespace
}  // namespace flexcrank::simbody
