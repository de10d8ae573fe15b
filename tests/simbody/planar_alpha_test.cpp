// Generalized-alpha on any planar mechanism (PlanarRunOptions::integrator
// kGeneralizedAlpha): it converges at second order to CPodes' answer on the
// flexible four-bar sampled in time, and on a motor's turns, where it keeps
// its whole steps and interpolates between the two that bracket each
// sample's angle; and shooting under it finds the flexible four-bar's
// steady state.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/planar_mechanism.h"
#include "support.h"

namespace flexcrank::simbody {
namespace {

using flexcrank::testing::bundled_text;

// The bundled compressor without its gas table and guide friction: a motor
// driving a flexible slider-crank whose loads are smooth (the table's kinks
// and the friction's 0.01 m/s switch, shorter than a step, make a
// fixed-step method's error depend on where they fall in a step).
PlanarMechanism smooth_compressor() {
  std::string text = bundled_text("fung_chen_1997_compressor");
  const std::string gas = "gas_force=\"600 100 0 0 100 400\"", friction = "friction=\"0.05\"";
  text.replace(text.find(gas), gas.size(), "gas_force=\"0 0 0 0 0 0\"");
  text.replace(text.find(friction), friction.size(), "friction=\"0\"");
  return PlanarMechanism(model::parse_planar_mechanism(text, "smooth_compressor.urdf"));
}

PlanarRun alpha_run(const PlanarMechanism& m, PlanarRunOptions o, int steps) {
  o.integrator = kGeneralizedAlpha;
  o.alpha.steps_per_period = steps;
  return run_planar_mechanism(m, o);
}

// Largest |a - b| over the samples of one joint's coordinate (column j).
double largest(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Eigen::Index j) {
  return (a.col(j) - b.col(j)).cwiseAbs().maxCoeff();
}

// Over 0.1 s of the flexible four-bar (10 samples), the error against
// CPodes at accuracy 1e-10 (its own error ~1e-10 of the motion, far below
// these) falls by 4 per halving of the step: second order. Measured ratios
// 3.77 (rocker angle) and 3.87 (coupler deflection); 3.5 .. 4.5 allowed for
// the third-order term at 800 steps a turn.
TEST(PlanarAlpha, FlexibleFourBarConvergesToCPodesAtSecondOrder) {
  const PlanarMechanism m(model::parse_planar_mechanism(bundled_text("four_bar_flexible"), "four_bar_flexible.urdf"));
  PlanarRunOptions o;
  o.t_end = 0.1;
  o.samples = 10;
  const PlanarRun ref = run_planar_mechanism(m, o);
  const PlanarRun coarse = alpha_run(m, o, 800), fine = alpha_run(m, o, 1600);
  const Eigen::Index rocker = 1;  // rocker_pivot
  ASSERT_EQ(m.spec().joints[rocker].name, "rocker_pivot");
  const double e1 = largest(coarse.q, ref.q, rocker), e2 = largest(fine.q, ref.q, rocker);
  const double d1 = largest(coarse.deflection, ref.deflection, 0), d2 = largest(fine.deflection, ref.deflection, 0);
  std::printf("  rocker angle error %.3g -> %.3g (ratio %.3f), deflection %.3g -> %.3g (ratio %.3f)\n", e1, e2, e1 / e2,
              d1, d2, d1 / d2);
  EXPECT_GT(e1 / e2, 3.5);
  EXPECT_LT(e1 / e2, 4.5);
  EXPECT_GT(d1 / d2, 3.5);
  EXPECT_LT(d1 / d2, 4.5);
  EXPECT_LT(e2, 2e-7);                   // measured 1.0e-7 rad (at 1600 steps a turn)
  EXPECT_EQ(fine.stats.steps, 10 * 51);  // ceil(1600 x 0.01 s / 0.314 s) = 51 steps a sample
  EXPECT_GT(fine.stats.jacobians, 0);
}

// A motor's turn sampled in its angle: generalized-alpha takes its steps
// per sample interval, equal, planned to end just past each sample's
// angle, and interpolates there (positions cubic Hermite, speeds the cubic
// through four steps: both below the method's h^2). The differences
// between 800, 1600 and 3200 steps a turn: the rod's deflection falls by 4
// per halving (Richardson; measured 3.95, 3.3 .. 4.7 allowed), the crank
// speed's by 3.6 (measured; more than 2 required: 2.5 with steps of a
// fixed length, which shift against the angle and the Jacobians' schedule
// from turn to turn; about 2e-6 of the speed at 800 steps). Landing by Newton's steps
// in time instead (steps a billionth of the others) broke the method's
// acceleration-like variable: the rod's stress grew 700 times in three
// turns of the bundled compressor.
TEST(PlanarAlpha, MotorsTurnsLandOnWholeStepsAtSecondOrder) {
  const PlanarMechanism m = smooth_compressor();
  PlanarRunOptions o;
  o.turns = 1;
  o.samples = 8;
  const PlanarRun a = alpha_run(m, o, 800), b = alpha_run(m, o, 1600), c = alpha_run(m, o, 3200);
  const Eigen::Index crank = 0;  // crank_drive
  ASSERT_EQ(m.spec().joints[crank].name, "crank_drive");
  const double u1 = largest(a.u, b.u, crank), u2 = largest(b.u, c.u, crank);
  const double d1 = largest(a.deflection, b.deflection, 0), d2 = largest(b.deflection, c.deflection, 0);
  std::printf("  crank speed differences %.3g, %.3g (ratio %.3f); deflection %.3g, %.3g (ratio %.3f)\n", u1, u2,
              u1 / u2, d1, d2, d1 / d2);
  EXPECT_GT(u1 / u2, 2);
  EXPECT_LT(u1 / u2, 4.7);
  EXPECT_LT(u1, 4e-4);  // measured 1.9e-4 rad/s of ~100
  EXPECT_GT(d1 / d2, 3.3);
  EXPECT_LT(d1 / d2, 4.7);
  // Every sample at its angle: 2 pi j / 8 to 1e-12 rad (1e-10 allowed).
  for (Eigen::Index j = 0; j < c.q.rows(); ++j) EXPECT_NEAR(c.q(j, crank), 2 * M_PI * j / 8.0, 1e-10);
  EXPECT_EQ(c.stats.halvings, 0);
}

// The bundled compressor's steady state by periods under generalized-alpha
// (its motor's turns sampled in the angle): the steps planned per sample
// interval keep their places in the angle, so the change between turns
// falls to the tolerance as under CPodes (measured 29 turns at 100 samples
// a turn, CPodes 27; with steps of a fixed length it stopped at 8e-6,
// above it). Its flywheel's mean speed is CPodes' 96.67500 rad/s to the
// method's error at 800 steps a turn (measured 1.7e-6 of it; 1e-5
// allowed), and the periods' observed contraction (the larger of the last
// two ratios) is about CPodes' monodromy multiplier, 0.570 (measured
// 0.606; CPodes' periods observe 0.595; 0.06 allowed).
TEST(PlanarAlpha, CompressorsSteadyStateByPeriods) {
  const PlanarMechanism m(
      model::parse_planar_mechanism(bundled_text("fung_chen_1997_compressor"), "fung_chen_1997_compressor.urdf"));
  PlanarRunOptions o;
  o.integrator = kGeneralizedAlpha;
  o.samples = 100;
  const PlanarRun r = run_planar_steady(m, o, PlanarSteadyOptions{});
  EXPECT_LE(r.steady.error_estimate, 1e-6);
  EXPECT_LE(r.steady.periods, 35);
  EXPECT_NEAR(2 * M_PI / r.steady.period, 96.67500, 1e-5 * 96.675);
  EXPECT_NEAR(r.steady.multiplier, 0.570, 0.06);
}

// The turn's end (q and u) from the compressor's assembled start with the
// crank's speed raised by e of it (then the loop's speeds projected).
Eigen::VectorXd turn_end(const PlanarMechanism& m, const PlanarRunOptions& o, double e) {
  SimTK::State s = m.assembled_state();
  const size_t crank = static_cast<size_t>(m.drive_joint());
  const int iu = m.y_index(s, crank);  // its q's place in Y, and in u (qdot = u, q first)
  s.updU()[iu] += e * m.u(s, crank);
  m.system().realize(s, SimTK::Stage::Velocity);
  m.system().projectU(s, 1e-14);
  PlanarRunOptions one = o;
  one.turns = 1;
  const PlanarRun r = run_planar_mechanism(m, one, s);
  const SimTK::Vector y = r.final_state.getY();
  Eigen::VectorXd x(r.final_state.getNQ() + r.final_state.getNU());
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = y[static_cast<int>(i)];
  return x;
}

// Smooth steps (AlphaStepping::smooth, what shooting's monodromy
// integrates): on the compressor with two 3-node elements, whose Newton
// iteration would be redone about 200 times a turn, a turn's end moves in
// proportion to a change of the start. The difference quotients for a
// change of the crank's speed by 1e-6 and by 1e-7 of it agree to 1e-3 of
// their size (measured 6.9e-5: the second-order term, and the projection
// after each step, which also acts only above its tolerance). Without
// smooth steps they differ by 2.5 times their size (measured): a perturbed turn that crosses
// a redo threshold jumps by up to a hundred Newton tolerances, as much as
// the perturbation moves it, which made shooting report a multiplier of 2.69
// for this stable orbit (CPodes: 0.570; with smooth steps 0.572).
TEST(PlanarAlpha, SmoothStepsMakeATurnASmoothFunctionOfItsStart) {
  model::PlanarMechanismSpec spec =
      model::parse_planar_mechanism(bundled_text("fung_chen_1997_compressor"), "fung_chen_1997_compressor.urdf");
  for (model::PlanarLink& l : spec.links)
    if (l.flexible) l.beam.elements = 2;
  const PlanarMechanism m(spec);
  PlanarRunOptions o;
  o.integrator = kGeneralizedAlpha;
  o.alpha.smooth = true;
  const Eigen::VectorXd x0 = turn_end(m, o, 0);
  const Eigen::VectorXd d6 = (turn_end(m, o, 1e-6) - x0) / 1e-6, d7 = (turn_end(m, o, 1e-7) - x0) / 1e-7;
  const double mismatch = (d6 - d7).cwiseAbs().maxCoeff() / d6.cwiseAbs().maxCoeff();
  std::printf("  difference quotients at 1e-6 and 1e-7 differ by %.3g of their size\n", mismatch);
  EXPECT_LT(mismatch, 1e-3);
}

// The largest change of a channel (column) from a's samples to b's,
// relative to its swing over b.
double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Eigen::Index c) {
  const Eigen::VectorXd now = b.col(c);
  return (now - a.col(c)).cwiseAbs().maxCoeff() / (now.array() - now.mean()).abs().maxCoeff();
}

// The steady state by shooting under generalized-alpha (samples a period,
// to the tolerance), and one more period from its end.
struct Shot {
  PlanarRun steady, next;
};
Shot shoot_and_go_on(const PlanarMechanism& m, int samples, double tolerance) {
  PlanarRunOptions o;
  o.integrator = kGeneralizedAlpha;
  o.samples = samples;
  PlanarSteadyOptions so;
  so.tolerance = tolerance;
  so.shooting = true;
  Shot shot;
  shot.steady = run_planar_steady(m, o, so);
  o.t_end = shot.steady.final_state.getTime() + shot.steady.steady.period;
  shot.next = run_planar_mechanism(m, o, shot.steady.final_state);
  return shot;
}

// Shooting under generalized-alpha (a smooth period map) on the flexible
// four-bar with two 2-node elements: x has 16 entries (the coupler's free
// node and its node 0's pin, the rocker; angles and speeds), so the run is
// 1 + 1 + 16 periods for the start's monodromy (its base period again with
// smooth steps), its corrections, and 1 + 16 for the steady state's (39
// measured, 4 corrections; periods take 53 to 1e-6 here). A further period
// from its end changes the rocker's angle and speed and the coupler's
// deflection by less than 10 times the tolerance of their swings (measured
// 4.7e-8 against the estimate 1.6e-8), and its multiplier is below 1
// (measured 0.701; the periods' observed contraction is 0.80).
TEST(PlanarAlpha, ShootingFindsTheFlexibleFourBarsSteadyState) {
  const model::PlanarMechanismSpec spec = testing::two_node_four_bar(2);
  const PlanarMechanism m(spec);
  const double tolerance = 1e-7;
  const Shot shot = shoot_and_go_on(m, 90, tolerance);
  const PlanarRun &r = shot.steady, &next = shot.next;
  const double change =
      std::max({relative(r.q, next.q, 1), relative(r.u, next.u, 1), relative(r.deflection, next.deflection, 0)});
  std::printf("  four-bar by shooting: %d periods, %d corrections, estimate %.3g, multiplier %.4f; a period on: %.3g\n",
              r.steady.periods, r.steady.newton_iterations, r.steady.error_estimate, r.steady.monodromy_multiplier,
              change);
  ASSERT_EQ(m.spec().joints[1].name, "rocker_pivot");
  EXPECT_FALSE(r.steady.polished);
  EXPECT_EQ(r.steady.periods, 1 + 1 + 16 + r.steady.newton_iterations + 1 + 16);
  EXPECT_LE(r.steady.error_estimate, tolerance);
  EXPECT_LT(change, 10 * tolerance);
  EXPECT_LT(r.steady.monodromy_multiplier, 1);
}

// Where a smooth period fails, shooting takes its monodromy again with
// Newton iterated to convergence. The seed's slider-crank with four 2-node
// elements (damping 0, 2e-5) sampled 8 times a turn has a smooth Jacobian
// only every 100 steps, and a smooth period diverges (NaN at t = 0.048 s,
// measured before the fallback). The periods its corrections are measured
// on take two Newton iterations a step, whose Jacobian that far apart goes
// stale and is refreshed where it happens to: turn after turn from the
// steady state they change by 1e-7 to 3e-7 (measured, with the rod's tip
// on the axis by a constraint or by its mobilizer alike), a floor the
// tolerance must stay above: 1e-6. With the fallback: 2 corrections to an
// estimate of 6.5e-7, multiplier 0.720 (CPodes' monodromy on the same rod:
// 0.719). A further turn from its end changes the crank pin's speed and the
// rod's deflection by less than 10 times the tolerance of their swings.
TEST(PlanarAlpha, ShootingTakesConvergedStepsWhereSmoothOnesFail) {
  model::MechanismSpec seed = model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
  seed.elements = 4;
  seed.rayleigh_alpha = 0;
  seed.rayleigh_beta = 2e-5;
  const PlanarMechanism m(model::planar_slider_crank(seed, "slider_crank", true));
  const double tolerance = 1e-6;
  const Shot shot = shoot_and_go_on(m, 8, tolerance);
  const PlanarRun &r = shot.steady, &next = shot.next;
  // The angles grow by a turn; the crank pin's speed and the deflection
  // are periodic (the prescribed crank's speed has no swing).
  const double change = std::max(relative(r.deflection, next.deflection, 0), relative(r.u, next.u, 1));
  std::printf(
      "  slider-crank by shooting: %d converged monodromies, %d corrections, estimate %.3g, multiplier %.4f; "
      "a turn on: %.3g\n",
      r.steady.converged_monodromies, r.steady.newton_iterations, r.steady.error_estimate,
      r.steady.monodromy_multiplier, change);
  EXPECT_GE(r.steady.converged_monodromies, 1);
  EXPECT_LE(r.steady.error_estimate, tolerance);
  EXPECT_LT(change, 10 * tolerance);
  EXPECT_LT(r.steady.monodromy_multiplier, 1);
}

}  // namespace
}  // namespace flexcrank::simbody
