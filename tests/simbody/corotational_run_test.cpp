// simbody::run_corotational and summarize_revolution: samples by crank
// angle for either drive, the steady-state error estimate against a long
// run, shooting against revolutions, the energy ledger, failures reported
// as statuses.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "analytic/timoshenko_beam.h"
#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/corotational_run.h"
#include "flexcrank/simbody/corotational_start.h"
#include "flexcrank/simbody/planar_slider_crank.h"
#include "support/bundled_models.h"

namespace flexcrank::simbody {
namespace {

model::MechanismSpec load(const char* file) {
  return model::load_model(std::string(FLEXCRANK_MODELS_DIR) + file);
}

TEST(CorotationalRun, PrescribedSpeedSamplesExactlyByCrankAngle) {
  // S samples per revolution at theta = 2 pi (k + j / S), whatever the
  // speed (the old time grid gave 199 to 201); theta = Omega t exactly
  // (Motion::Steady), so the mean speed is Omega to rounding.
  model::MechanismSpec spec = load("/fung_chen_1997.urdf");
  for (const double W : {77.0, 199.0, 1000.0}) {
    spec.Omega = W;
    const PlanarSliderCrank m(model::planar_slider_crank(spec, "slider_crank"));
    CorotationalRunOptions o;
    o.periods = 2;
    o.samples = 64;
    const CorotationalRun run = run_corotational(m, o);
    ASSERT_EQ(run.status, CorotationalRun::Status::ok) << run.message;
    EXPECT_EQ(run.revolutions, 2);
    EXPECT_NEAR(run.mean_speed, W, 1e-9 * W);
    ASSERT_EQ(run.last_revolution.size(), 64u) << W;
    for (size_t j = 0; j < 64; ++j) {
      EXPECT_NEAR(run.last_revolution[j].theta, 2 * M_PI * (1 + j / 64.0), 1e-12) << W << " " << j;
    }
    // The energy balance over the revolution to the integrator's accuracy:
    // CPodes' 1e-8 is a local error per step; measured 2e-7 of the gross
    // work (3-node element, 9 node bodies), asserted 1e-6 (the validity
    // bound of the CLI).
    EXPECT_GT(run.gross_work, 0);
    EXPECT_LT(run.energy_balance_residual, 1e-6 * run.gross_work) << W;
  }
}

// The bundled compressor (torque-driven) with 2-node elements, cheaper to
// run to a steady state.
model::PlanarMechanismSpec two_node_compressor(const model::MechanismSpec& spec) {
  return model::planar_slider_crank(spec, "slider_crank", true);
}

// The last revolution's S samples at theta = 2 pi (k + j / S), k the last
// revolution, to 1e-10 (1e-12 of the angle expected).
void expect_on_their_angles(const CorotationalRun& run, size_t S) {
  ASSERT_EQ(run.last_revolution.size(), S);
  const double k = run.revolutions - 1;
  for (size_t j = 0; j < S; ++j) {
    EXPECT_NEAR(run.last_revolution[j].theta, 2 * M_PI * (k + static_cast<double>(j) / S), 1e-10) << j;
  }
}

TEST(CorotationalRun, TorqueDrivenCrankSamplesAtItsAnglesAndReachesTheTolerance) {
  // The crank angle is a state: samples land on 2 pi (k + j / S) by
  // prediction and Hermite interpolation, to 1e-12 of the angle.
  const model::MechanismSpec spec = load("/fung_chen_1997_compressor.urdf");
  ASSERT_TRUE(spec.motor.torque_driven);
  const PlanarSliderCrank m(two_node_compressor(spec));
  CorotationalRunOptions o;
  o.tolerance = 1e-5;
  o.samples = 50;
  const CorotationalRun run = run_corotational(m, o);
  ASSERT_EQ(run.status, CorotationalRun::Status::ok) << run.message;
  EXPECT_GE(run.revolutions, 4);
  EXPECT_LE(run.steady_error_estimate, o.tolerance);
  expect_on_their_angles(run, 50);
  EXPECT_NE(run.last_revolution[1].t - run.last_revolution[0].t, run.last_revolution[30].t - run.last_revolution[29].t);
  // A tolerance below the integrator's floor (at accuracy 1e-6 the
  // differences level off near 1e-4): stopped once they stop falling (16
  // revolutions without a fall), not after max_periods.
  CorotationalRunOptions coarse = o;
  coarse.accuracy = 1e-6;
  coarse.tolerance = 1e-7;
  const CorotationalRun floor = run_corotational(m, coarse);
  EXPECT_EQ(floor.status, CorotationalRun::Status::not_converged);
  EXPECT_NE(floor.message.find("stopped falling"), std::string::npos) << floor.message;
  EXPECT_LT(floor.revolutions, 100);
  // Too few revolutions allowed: reported, not thrown.
  o.max_periods = 2;
  o.tolerance = 1e-12;
  const CorotationalRun capped = run_corotational(m, o);
  EXPECT_EQ(capped.status, CorotationalRun::Status::not_converged);
  EXPECT_NE(capped.message.find("2 revolutions"), std::string::npos) << capped.message;
}

// Generalized-alpha under the motor: its steps stay whole and each sample
// is interpolated between the two that bracket its angle (landing by
// Newton's steps in time, a billionth of a step at the last, broke the
// method: the compressor never reached its steady state). It reaches the
// tolerance, on the angles, and the mean speed and the speed's range are
// CPodes' to its h^2 error at 800 steps a revolution: measured 5.5e-7 and
// 3e-6 of them; 5e-6 and 3e-5 allowed.
TEST(CorotationalRun, GeneralizedAlphaReachesATorqueDrivenCranksSteadyState) {
  const model::MechanismSpec spec = load("/fung_chen_1997_compressor.urdf");
  const PlanarSliderCrank m(two_node_compressor(spec));
  CorotationalRunOptions o;
  o.tolerance = 1e-5;
  o.samples = 50;
  const CorotationalRun cpodes = run_corotational(m, o);
  o.integration.method = CorotationalIntegrator::generalized_alpha;
  const CorotationalRun alpha = run_corotational(m, o);
  ASSERT_EQ(cpodes.status, CorotationalRun::Status::ok) << cpodes.message;
  ASSERT_EQ(alpha.status, CorotationalRun::Status::ok) << alpha.message;
  EXPECT_LE(alpha.steady_error_estimate, o.tolerance);
  expect_on_their_angles(alpha, 50);
  const RevolutionSummary a = summarize_revolution(alpha.last_revolution);
  const RevolutionSummary c = summarize_revolution(cpodes.last_revolution);
  std::printf("  mean speed %.9g vs %.9g, speed range %.6g vs %.6g (%d and %d revolutions)\n", alpha.mean_speed,
              cpodes.mean_speed, a.speed_max - a.speed_min, c.speed_max - c.speed_min, alpha.revolutions,
              cpodes.revolutions);
  EXPECT_NEAR(alpha.mean_speed, cpodes.mean_speed, 5e-6 * cpodes.mean_speed);
  EXPECT_NEAR(a.speed_max - a.speed_min, c.speed_max - c.speed_min, 3e-5 * (c.speed_max - c.speed_min));
  EXPECT_EQ(alpha.stats.halvings, 0);
}

TEST(CorotationalRun, CpuLimitIsAStatusAndBadOptionsThrow) {
  const model::MechanismSpec spec = load("/fung_chen_1997.urdf");
  const PlanarSliderCrank m(model::planar_slider_crank(spec, "slider_crank"));
  CorotationalRunOptions o;
  o.periods = 100000;
  o.max_cpu_s = 1e-3;
  EXPECT_EQ(run_corotational(m, o).status, CorotationalRun::Status::cpu_limit);
  o.samples = 3;
  EXPECT_THROW(run_corotational(m, o), std::invalid_argument);
}

TEST(CorotationalRun, SummaryTakesExtremesAndMeans) {
  FlexibleSliderCrank::Sample a{}, b{};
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

namespace flexcrank::simbody {
namespace {

TEST(CorotationalTransient, FreeVibrationFromAStateFileHasTheBeamsFrequency) {
  // A start state through its file: the rod bent into v = a sin(pi s / L)
  // (sections along the slope) on a crank turning at 1e-3 rad/s, no damping.
  // The rod is then a simply supported Timoshenko beam in free vibration
  // (A on the nearly still crank pin, B on the slider axis): the midspan
  // deflection oscillates at the first pinned frequency, closed form
  // (tests/analytic). The 3-node elements' mesh error at 4 elements, the
  // damping and the crossing interpolation (200 samples per period) are
  // below 1e-4 (measured below).
  model::MechanismSpec spec = load("/fung_chen_1997.urdf");
  spec.Omega = 1e-3;
  spec.rayleigh_alpha = 0;
  spec.rayleigh_beta = 1e-7;  // damps the axial and high bending modes, not the first (zeta 4e-5)
  spec.elements = 4;
  const fe::BeamSection section = model::make_section(spec);
  const PlanarSliderCrank m(model::planar_slider_crank(spec, "slider_crank"));
  CorotationalStart start = start_of(m, m.initial_state());
  const double a = 1e-5, L = spec.L;
  for (size_t i = 0; i < start.nodes.size(); ++i) {
    const double s = m.rod().layout().station[i];
    start.nodes[i].y += a * std::sin(M_PI * s / L);
    start.nodes[i].angle += std::atan(a * M_PI / L * std::cos(M_PI * s / L));
  }
  const CorotationalStart read = model::parse_start(model::format_start(start), "start.csv");
  ASSERT_EQ(read.nodes.size(), start.nodes.size());
  EXPECT_EQ(read.nodes[4].y, start.nodes[4].y);  // 17 digits: exact round trip
  const double w1 = analytic::timoshenko_pinned_bending(section, L, 1), T1 = 2 * M_PI / w1;
  TransientOptions o;
  o.t_end = 4 * T1;
  o.dt = T1 / 200;
  o.accuracy = 1e-8;
  const SimTK::State s0 = state_from(m, read);
  const TransientRun run = run_transient(m, s0, o);
  ASSERT_EQ(run.status, CorotationalRun::Status::ok);
  EXPECT_NEAR(run.history.front().midspan_deflection, a, 1e-12);
  // Upward zero crossings of the midspan deflection, linearly interpolated.
  std::vector<double> up;
  for (size_t k = 1; k < run.history.size(); ++k) {
    const double d0 = run.history[k - 1].midspan_deflection, d1 = run.history[k].midspan_deflection;
    if (d0 < 0 && d1 >= 0)
      up.push_back(run.history[k - 1].t + (run.history[k].t - run.history[k - 1].t) * d0 / (d0 - d1));
  }
  ASSERT_GE(up.size(), 3u);
  const double period = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
  std::printf("free vibration: %.8g rad/s against Timoshenko's %.8g (%.3g)\n", 2 * M_PI / period, w1,
              2 * M_PI / period / w1 - 1);
  EXPECT_NEAR(2 * M_PI / period / w1, 1, 1e-4);
  // The energy ledger balances to the integrator's accuracy of the strain
  // energy it started with.
  EXPECT_LT(run.energy_balance_residual, 1e-4 * m.rod().strain_energy(s0));
}

TEST(CorotationalTransient, StateFileErrorsNameTheLine) {
  const model::MechanismSpec spec = load("/fung_chen_1997.urdf");
  const PlanarSliderCrank m(model::planar_slider_crank(spec, "slider_crank"));
  auto error = [&](const std::string& text) {
    try {
      state_from(m, model::parse_start(text, "s.csv"));
    } catch (const model::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string head = "flexcrank-corotational-state,1\nt,0\ncrank,0,100\n";
  EXPECT_EQ(error("t,0\n"), "s.csv: line 1: expected the header 'flexcrank-corotational-state,1'");
  EXPECT_EQ(error(head + "node,0,1,2\n"), "s.csv: line 4: node takes 7 values, got 3");
  EXPECT_EQ(error(head + "node,0,x,0,0,0,0,0\n"), "s.csv: line 4: expected a finite number, got 'x'");
  EXPECT_EQ(error(head + "node,1,0,0,0,0,0,0\nnode,1,0,0,0,0,0,0\n"), "s.csv: line 5: node 1 given twice");
  EXPECT_EQ(error(head + "node,1,0,0,0,0,0,0\n"), "s.csv: node 0 missing");
  EXPECT_EQ(error(head + "node,0,0,0,0,0,0,0\nnode,1,0,0,0,0,0,0\n"),
            "start state: 2 nodes for a rod of 9 (3-node elements)");
  // The rest state with B lifted off the axis.
  CorotationalStart s = start_of(m, m.initial_state());
  s.nodes.back().y = 1e-6;
  EXPECT_EQ(error(model::format_start(s)),
            "start state: node B's y (the slider axis is y = 0) is off by 1e-06 (tolerance 1e-09)");
}

}  // namespace
}  // namespace flexcrank::simbody

namespace flexcrank::simbody {
namespace {

// Two elements: the steady-state machinery does not depend on the mesh,
// and shooting's monodromy costs a revolution per coordinate.
model::MechanismSpec two_elements(model::MechanismSpec s) {
  s.elements = 2;
  return s;
}

// The compressor (motor drive, flywheel, gas load) on two 2-node elements,
// 64 samples per revolution: its slowest transient is the flywheel's speed
// (mu ~0.57 per revolution), the rod's damping is heavy.
struct Compressor {
  model::MechanismSpec spec = two_elements(load("/fung_chen_1997_compressor.urdf"));
  model::PlanarMechanismSpec planar() const { return model::planar_slider_crank(spec, "slider_crank", true); }
};

TEST(CorotationalSteady, EstimateTracksTheTrueDistanceAndShootingFindsTheSameState) {
  const Compressor c;
  const PlanarSliderCrank m(c.planar());
  CorotationalRunOptions o;
  o.samples = 64;
  o.tolerance = 1e-7;  // the reference: ~10 times the accuracy's noise floor (corotational_run.h)
  const CorotationalRun ref = run_corotational(m, o);
  ASSERT_EQ(ref.status, CorotationalRun::Status::ok) << ref.message;
  // Eight revolutions: the estimate against the true distance from the
  // reference. d mu / (1 - mu) is exact for one geometric mode; measured
  // 1.568e-3 against 1.551e-3 (mu 0.575); 20% allows for the faster modes.
  CorotationalRunOptions eight = o;
  eight.periods = 8;
  const CorotationalRun run = run_corotational(m, eight);
  ASSERT_EQ(run.status, CorotationalRun::Status::ok) << run.message;
  EXPECT_EQ(run.multiplier_source, "observed contraction");
  const double truth = revolution_difference(ref.last_revolution, run.last_revolution, true);
  EXPECT_GT(truth, 1e-4);  // far from the reference: the comparison means something
  EXPECT_NEAR(run.steady_error_estimate / truth, 1, 0.2);
  // Shooting in the crank angle (the period an unknown): the same steady
  // state, to the two tolerances plus the accuracy's noise floor (~1e-8).
  CorotationalRunOptions sh = o;
  sh.steady = CorotationalSteady::shooting;
  sh.tolerance = 1e-7;
  const CorotationalRun shot = run_corotational(m, sh);
  ASSERT_EQ(shot.status, CorotationalRun::Status::ok) << shot.message;
  EXPECT_EQ(shot.multiplier_source, "monodromy");
  EXPECT_NEAR(shot.floquet_multiplier, 0.6, 0.1);
  EXPECT_LT(revolution_difference(ref.last_revolution, shot.last_revolution, true), 3e-7);
  EXPECT_NEAR(shot.mean_speed, ref.mean_speed, 1e-6 * ref.mean_speed);
  ASSERT_EQ(shot.last_revolution.size(), 64u);
  EXPECT_NEAR(shot.last_revolution[10].theta, 2 * M_PI * 10 / 64, 1e-12);
}

using flexcrank::testing::lightly_damped;

TEST(CorotationalSteady, ShootingAgreesWithRevolutionsOnALightlyDampedRod) {
  // Prescribed speed, beta = 2e-5 s (the rod's first mode decays by ~0.7
  // per revolution): revolutions and shooting to 1e-7 agree to the two
  // tolerances plus the noise floor (on four elements: 49 revolutions
  // against 31, 1.5e-8 apart); the monodromy's largest multiplier is below 1.
  const PlanarSliderCrank m(
      model::planar_slider_crank(lightly_damped(two_elements(load("/fung_chen_1997.urdf"))), "slider_crank", true));
  CorotationalRunOptions o;
  o.samples = 64;
  o.tolerance = 1e-7;
  const CorotationalRun rev = run_corotational(m, o);
  ASSERT_EQ(rev.status, CorotationalRun::Status::ok) << rev.message;
  o.steady = CorotationalSteady::shooting;
  const CorotationalRun shot = run_corotational(m, o);
  ASSERT_EQ(shot.status, CorotationalRun::Status::ok) << shot.message;
  EXPECT_LT(shot.floquet_multiplier, 1);
  EXPECT_GT(shot.floquet_multiplier, 0.3);
  EXPECT_LT(revolution_difference(rev.last_revolution, shot.last_revolution, false), 3e-7);
  EXPECT_THROW(revolution_difference(rev.last_revolution, {}, false), std::invalid_argument);
}

// CPodes on the finest light-damping mesh of the work-precision chart
// (2-node elements, 16 of them: 17 node bodies; beta = 2e-5 s and no
// alpha, as `corotational --damping 0,2e-5 --element 2-node --elements 16
// --accuracy 1e-6`) for 14 revolutions from the rigid start. Simbody's
// CPodesIntegrator fell into its order-1 trap here after 11.8 revolutions
// and spent the CPU cap on it (some 500,000 realizations a revolution;
// docs/benchmarks.md, "The CPodes collapse"). The planar runs' own CPodes
// driver, whose tolerances do not tighten as a component passes through
// zero, measured 10,700 a revolution over the same 14 (4.5 s). Asserted:
// the run ends under a cap of 120 s, at no more than 40,000 a revolution.
TEST(CorotationalRun, CPodesDoesNotCollapseOnAFineLightlyDampedMesh) {
  model::MechanismSpec spec = lightly_damped(load("/fung_chen_1997.urdf"));
  spec.elements = 16;
  const PlanarSliderCrank m(model::planar_slider_crank(spec, "slider_crank", true));
  CorotationalRunOptions o;
  o.periods = 14;
  o.accuracy = 1e-6;
  o.max_cpu_s = 120;
  const CorotationalRun run = run_corotational(m, o);
  ASSERT_EQ(run.status, CorotationalRun::Status::ok) << run.message;
  EXPECT_EQ(run.revolutions, 14);
  const double per_revolution = static_cast<double>(run.stats.realizations) / run.revolutions;
  std::printf("CPodes 1e-6, 17 node bodies: %.0f realizations a revolution\n", per_revolution);
  EXPECT_LT(per_revolution, 40000);
}

}  // namespace
}  // namespace flexcrank::simbody
