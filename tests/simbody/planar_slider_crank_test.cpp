// The slider-crank of `corotational` as a planar mechanism
// (model::planar_slider_crank): a corotational state maps onto the planar
// mechanism's and back (model::slider_crank_state, corotational_start),
// and at the same state both systems report the same sample to rounding
// (PlanarSliderCrank::sample against CorotationalSliderCrank::sample), their
// accelerations solved through different coordinates.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/model/state_file.h"
#include "flexcrank/simbody/corotational_run.h"
#include "flexcrank/simbody/corotational_start.h"
#include "flexcrank/simbody/planar_mechanism.h"
#include "flexcrank/simbody/planar_slider_crank.h"
#include "flexcrank/simbody/slider_crank_sample.h"
#include "support/corotational_slider_crank.h"

namespace flexcrank::simbody {
namespace {

model::MechanismSpec bundled(const std::string& name) {
  return model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/" + name + ".urdf");
}

// The corotational mechanism's state after `t` s from its rigid start
// (deformed, and its crank turning: every output away from zero), by its
// own integration; a copy, which its caller realizes.
SimTK::State deformed(const CorotationalSliderCrank& m, double t) {
  return integrate_to(m, m.rest_state(0), {t}, 1e-10).back();
}

// a and b field by field: each to `relative` of its scale.
void expect_same_sample(const SliderCrankSample& a, const SliderCrankSample& b, double relative) {
  auto near = [&](double x, double y, double scale, const char* what) { EXPECT_NEAR(x, y, relative * scale) << what; };
  const double force = std::max(a.reaction_A.norm(), a.reaction_B.norm());
  near(a.t, b.t, 1, "t");
  near(a.theta, b.theta, 1, "theta");
  near(a.omega, b.omega, std::abs(a.omega), "omega");
  near(a.crank_torque, b.crank_torque, std::abs(a.crank_torque), "crank torque");
  for (int k = 0; k < 2; ++k) {
    near(a.reaction_A[k], b.reaction_A[k], force, "R_A");
    near(a.reaction_B[k], b.reaction_B[k], force, "R_B");
  }
  near(a.normal_force, b.normal_force, force, "guide normal force");
  near(a.slider_x, b.slider_x, std::abs(a.slider_x), "slider x");
  near(a.slider_v, b.slider_v, std::abs(a.slider_v), "slider v");
  near(a.midspan_deflection, b.midspan_deflection, std::abs(a.midspan_deflection), "midspan deflection");
  near(a.midspan_deflection_rigid, b.midspan_deflection_rigid, std::abs(a.midspan_deflection_rigid),
       "midspan deflection, rigid frame");
  near(a.D_B, b.D_B, std::abs(a.D_B), "D_B");
  near(a.peak_stress, b.peak_stress, a.peak_stress, "peak stress");
  EXPECT_EQ(a.peak_element, b.peak_element);
  ASSERT_EQ(a.resultants.size(), b.resultants.size());
  double N = 0, M = 0;
  for (const CorotationalBeam::Resultants& r : a.resultants) {
    N = std::max({N, std::abs(r.N), std::abs(r.Q)});
    M = std::max({M, std::abs(r.M_a), std::abs(r.M_b)});
  }
  for (size_t e = 0; e < a.resultants.size(); ++e) {
    near(a.resultants[e].N, b.resultants[e].N, N, "N");
    near(a.resultants[e].Q, b.resultants[e].Q, N, "Q");
    near(a.resultants[e].M_a, b.resultants[e].M_a, M, "M_a");
    near(a.resultants[e].M_b, b.resultants[e].M_b, M, "M_b");
  }
  ASSERT_EQ(a.node_displacement.size(), b.node_displacement.size());
  const double u = a.node_displacement.back().norm();
  for (size_t i = 0; i < a.node_displacement.size(); ++i) {
    near(a.node_displacement[i][0], b.node_displacement[i][0], u, "node u");
    near(a.node_displacement[i][1], b.node_displacement[i][1], u, "node v");
  }
}

struct Case {
  std::string model;
  double t;  // into the run: deformed and turning
};

// The two samples agree to rounding: 1e-12 of each field's scale, or more
// where the planar mechanism's rod tip is mobilized on the axis (the seed:
// no slider body, the tip's loop its mobilizer). That tip's position comes
// through the mobilizer's inverse transform, a few roundings of L
// (4 eps L allowed), which a sub-element's axial stiffness EA/l turns into
// that much force: relative to the smallest force scale (the reactions',
// the resultants'). The seed: EA/l = 5.3e8 N/m, 4 eps L = 2.3e-16 m,
// 1.2e-7 N of forces near 7 N: 1.7e-8 (measured 6e-9 for N, 1.4e-9 for R_B).
double tolerance(const PlanarSliderCrank& planar, const SliderCrankSample& a, const fe::BeamSection& sec) {
  const CorotationalBeam& rod = planar.rod();
  if (rod.last_node().getNumQ(planar.system().getDefaultState()) != 2) return 1e-12;
  double force = std::max(a.reaction_A.norm(), a.reaction_B.norm()), N = 0;
  for (const CorotationalBeam::Resultants& r : a.resultants) N = std::max({N, std::abs(r.N), std::abs(r.Q)});
  force = std::min(force, N);
  const double stiffness = sec.E() * sec.A() / rod.layout().sub_length;
  return std::max(1e-12, stiffness * 4 * std::numeric_limits<double>::epsilon() * rod.length() / force);
}

class SameState : public ::testing::TestWithParam<Case> {};

// The compressor (a motor, the slider body, the gas table, friction on the
// guide, gravity) and the seed (a prescribed crank, the rod's tip on the
// axis without a slider body): the corotational state after a few
// milliseconds, mapped onto the planar mechanism, gives the same sample.
// Positions and speeds are copied (node 0's angular velocity as the
// crank's plus its pin's), the accelerations (reactions, the prescribed
// crank's torque) solved through different coordinates: they agree to
// rounding (measured: positions exactly, reactions and resultants to
// 1.5e-13 of each field's largest, the torque to 4e-14; 1e-12 allowed).
// The planar mechanism's own reactions (Simbody's, from its mobilizers and
// loop multipliers) are the sample's Newton on the end nodes to rounding
// too.
TEST_P(SameState, CorotationalStateGivesTheCorotationalSample) {
  const model::MechanismSpec spec = bundled(GetParam().model);
  const CorotationalSliderCrank c(model::make_section(spec), corotational_options(spec));
  const SimTK::State sc = deformed(c, GetParam().t);
  c.system().realize(sc, SimTK::Stage::Acceleration);  // a copy keeps no realization
  const PlanarSliderCrank planar(model::planar_slider_crank(spec, "slider_crank"));
  const PlanarMechanism& p = planar.mechanism();
  const SimTK::State sp = p.state_from(model::slider_crank_state(start_of(c, sc), p.spec()));
  const SliderCrankSample a = c.sample(sc), b = planar.sample(sp);
  EXPECT_GT(std::abs(a.D_B), 1e-9);
  expect_same_sample(a, b, tolerance(planar, a, model::make_section(spec)));
  const double force = std::max(a.reaction_A.norm(), a.reaction_B.norm());
  const SimTK::Vec2 R_A = p.joint_reaction(sp, 1), R_B = p.loop_reaction(sp, 0);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(R_A[k], b.reaction_A[k], 1e-12 * force);
    EXPECT_NEAR(R_B[k], b.reaction_B[k], 1e-12 * force);
  }
  const double guide = p.spec().find_joint("slider_guide") ? p.joint_reaction(sp, 2)[1] : R_B[1];
  EXPECT_NEAR(guide, b.normal_force, 1e-12 * force);
}

INSTANTIATE_TEST_SUITE_P(PlanarSliderCrank, SameState,
                         ::testing::Values(Case{"fung_chen_1997_compressor", 0.004}, Case{"fung_chen_1997", 0.002}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return i.param.model == "fung_chen_1997" ? std::string("Seed") : std::string("Compressor");
                         });

// The rigid-frame coordinates on the planar system: state_at and
// independent_state are each other's inverse to rounding, and the state
// they make is the corotational mechanism's (the same sample to rounding,
// 1e-12 as above), for the compressor's motor (the crank speed one of the
// coordinates) and the seed's prescribed crank.
TEST_P(SameState, IndependentCoordinatesMakeTheSameState) {
  const model::MechanismSpec spec = bundled(GetParam().model);
  const CorotationalSliderCrank c(model::make_section(spec), corotational_options(spec));
  const PlanarSliderCrank planar(model::planar_slider_crank(spec, "slider_crank"));
  const SimTK::State deformed_state = deformed(c, GetParam().t);
  c.system().realize(deformed_state, SimTK::Stage::Acceleration);  // a copy keeps no realization
  const Eigen::VectorXd z = c.independent_state(deformed_state);
  ASSERT_EQ(planar.independent_size(), c.independent_size());
  const double theta = 1.3;
  const SimTK::State sc = c.state_at(theta, z), sp = planar.state_at(theta, z);
  c.system().realize(sc, SimTK::Stage::Acceleration);
  planar.system().realize(sp, SimTK::Stage::Acceleration);
  const Eigen::VectorXd back = planar.independent_state(sp);
  EXPECT_LE((back - z).cwiseAbs().maxCoeff(), 1e-12 * z.cwiseAbs().maxCoeff());
  const SliderCrankSample a = planar.sample(sp);
  expect_same_sample(a, c.sample(sc), tolerance(planar, a, model::make_section(spec)));
  const SimTK::State rc = c.initial_state(), rp = planar.initial_state();
  c.system().realize(rc, SimTK::Stage::Acceleration);
  planar.system().realize(rp, SimTK::Stage::Acceleration);
  Eigen::VectorXd rigid = Eigen::VectorXd::Zero(z.size());
  if (spec.motor.torque_driven) rigid[z.size() - 1] = spec.Omega;  // the crank's speed, last
  EXPECT_LE((planar.independent_state(rp) - rigid).cwiseAbs().maxCoeff(), 1e-12 * spec.Omega);
  EXPECT_NEAR(planar.mechanical_energy(rp), c.mechanical_energy(rc), 1e-12 * c.mechanical_energy(rc));
}

// The largest change of field f between two revolutions' samples, relative
// to its largest magnitude over a's.
template <class F>
double revolution_gap(const std::vector<SliderCrankSample>& a, const std::vector<SliderCrankSample>& b, F f) {
  double gap = 0, big = 0;
  for (size_t j = 0; j < a.size(); ++j) {
    gap = std::max(gap, std::abs(f(a[j]) - f(b[j])));
    big = std::max(big, std::abs(f(a[j])));
  }
  return gap / big;
}

// The same motion on either system: both integrate the same equations in
// different coordinates (the slider's guide a loop of the planar
// mechanism, the crank's motor one force of it), so that they agree to the
// integrator's error, not to rounding. The planar one is run_transient's
// (`corotational --t-end`), the reference is integrated by its own CPodes
// loop (integrate_to) to the same times: two turns of the compressor from
// the rigid start, 40 samples a turn, compared over the second (the rod's
// axial vibration from the start still ringing). Every field's largest gap
// relative to its largest value, at accuracy 1e-11: measured 4e-12 for the
// crank angle, 3e-11 the speed, 2.4e-10 the torque, 1.1e-8 to 4.5e-8 the
// reactions and the axial force, 2.2e-9 the stress, 3.3e-7 D_B (the
// slider's small departure from its rigid travel), 8e-10 the node
// displacements' Fourier coefficients (revolution_difference); 2e-6
// allowed, six times D_B's. (Samples landed on crank angles
// are a different state: at the dead center the slider's speed, 1e-4 m/s,
// is inside the friction's tanh width of 1e-3 m/s, where a landing's
// 5e-9 m/s moves the guide's reaction by 2.4 N in 308 N; that landing is
// tested on its own, by RevolutionsAreThePlanarSteadyStateByTheRodsMeasure
// and run_corotational's tests.)
TEST(PlanarSliderCrank, MotionAgreesWithTheCorotationalMechanism) {
  const model::MechanismSpec spec = bundled("fung_chen_1997_compressor");
  const CorotationalSliderCrank c(model::make_section(spec), corotational_options(spec));
  const PlanarSliderCrank planar(model::planar_slider_crank(spec, "slider_crank"));
  constexpr int kSamples = 40;
  const double T = 2 * M_PI / spec.Omega;
  TransientOptions o;
  o.t_end = 2 * T;
  o.dt = T / kSamples;
  o.accuracy = 1e-11;
  const TransientRun run = run_transient(planar, planar.initial_state(), o);
  ASSERT_EQ(run.status, CorotationalRun::Status::ok) << run.message;
  ASSERT_EQ(run.history.size(), 2u * kSamples + 1);
  const std::vector<SliderCrankSample> y(run.history.begin() + kSamples, run.history.end() - 1);
  std::vector<double> times;
  for (const SliderCrankSample& v : y) times.push_back(v.t);
  const std::vector<SimTK::State> states = integrate_to(c, c.initial_state(), times, o.accuracy);
  std::vector<SliderCrankSample> x;
  for (const SimTK::State& s : states) x.push_back(c.sample(s));
  constexpr double kAllowed = 2e-6;
  EXPECT_LE(revolution_difference(x, y, true), kAllowed);
  using S = const SliderCrankSample&;
  const double gaps[] = {
      revolution_gap(x, y, [](S v) { return v.theta; }),
      revolution_gap(x, y, [](S v) { return v.omega; }),
      revolution_gap(x, y, [](S v) { return v.crank_torque; }),
      revolution_gap(x, y, [](S v) { return v.reaction_A.norm(); }),
      revolution_gap(x, y, [](S v) { return v.reaction_B.norm(); }),
      revolution_gap(x, y, [](S v) { return v.resultants.front().N; }),
      revolution_gap(x, y, [](S v) { return v.peak_stress; }),
      revolution_gap(x, y, [](S v) { return v.D_B; }),
  };
  std::printf("gaps: revolution_difference %.2g; theta, speed, torque, R_A, R_B, N, stress, D_B:",
              revolution_difference(x, y, true));
  for (double g : gaps) std::printf(" %.2g", g);
  std::printf("\n");
  for (double g : gaps) EXPECT_LE(g, kAllowed);
  // The planar system's energy balance over the two turns, with the motor,
  // the gas table, the guide's friction, gravity and the rod's damping,
  // through the slider-crank's ledger (net_work, gross_power): measured
  // 1.8e-8 J of 66 J of gross work, 1e-6 of it allowed.
  std::printf("energy balance: %.2g J of %.3g J\n", run.energy_balance_residual, run.gross_work);
  EXPECT_LE(run.energy_balance_residual, 1e-6 * run.gross_work);
}

// The rod's nodes in its rigid frame and the crank's speed: run_corotational's
// steady-state measure, as a planar run's measure (PlanarRunOptions::measure).
Eigen::VectorXd rod_measure(const PlanarSliderCrank& m, const SimTK::State& s) {
  const SliderCrankSample x = m.sample(s);
  Eigen::VectorXd v(2 * static_cast<Eigen::Index>(x.node_displacement.size()) + 1);
  for (size_t i = 0; i < x.node_displacement.size(); ++i) {
    v(2 * static_cast<Eigen::Index>(i)) = x.node_displacement[i][0];
    v(2 * static_cast<Eigen::Index>(i) + 1) = x.node_displacement[i][1];
  }
  v(v.size() - 1) = x.omega;
  return v;
}

// run_corotational's revolutions of a PlanarSliderCrank are the planar
// run's steady state by the rod's measure (the Fourier coefficients of the
// rod's nodes in its rigid frame, and of the crank's speed): one
// integration, so the same turns, change, multiplier and estimate, and its
// last revolution the measured period, exactly. On the compressor, 20
// samples a turn, to 1e-4: 13 turns, change 6.95e-5, multiplier 0.572,
// estimate 9.29e-5 (before the revolutions ran on the planar path their own
// loop gave these to 1.8e-16, 3e-14 and 2.5e-16).
TEST(PlanarSliderCrank, RevolutionsAreThePlanarSteadyStateByTheRodsMeasure) {
  const PlanarSliderCrank planar(model::planar_slider_crank(bundled("fung_chen_1997_compressor"), "slider_crank"));
  CorotationalRunOptions co;
  co.samples = 20;
  co.tolerance = 1e-4;
  int calls = 0;
  co.on_revolution = [&calls](int, int) { ++calls; };
  const CorotationalRun a = run_corotational(planar, co);
  ASSERT_EQ(a.status, CorotationalRun::Status::ok) << a.message;
  PlanarRunOptions po;
  po.samples = co.samples;
  po.accuracy = co.accuracy;
  po.integrator = "cpodes";
  po.every_step = false;
  po.measure = [&planar](const SimTK::State& s) { return rod_measure(planar, s); };
  PlanarSteadyOptions so;
  so.tolerance = co.tolerance;
  so.by_measure = true;
  so.measure_speeds = 1;
  const PlanarRun b = run_planar_steady(planar.mechanism(), po, so);
  ASSERT_TRUE(b.steady.by_angle);
  EXPECT_EQ(b.steady.periods, a.revolutions);
  EXPECT_EQ(calls, a.revolutions);
  EXPECT_GE(a.revolutions, 3);
  EXPECT_EQ(b.steady.change, a.difference);
  EXPECT_EQ(b.steady.multiplier, a.floquet_multiplier);
  EXPECT_EQ(b.steady.error_estimate, a.steady_error_estimate);
  EXPECT_LE(a.steady_error_estimate, co.tolerance);
  EXPECT_EQ(a.mean_speed, 2 * M_PI / b.steady.period);
  EXPECT_EQ(a.energy_balance_residual, b.energy_balance_residual);
  EXPECT_EQ(a.gross_work, b.gross_work);
  ASSERT_EQ(b.measured.rows(), co.samples + 1);
  ASSERT_EQ(b.measured.cols(), 2 * planar.rod().nodes() + 1);
  ASSERT_EQ(a.last_revolution.size(), static_cast<size_t>(co.samples));
  for (Eigen::Index j = 0; j < co.samples; ++j) {
    const SliderCrankSample& x = a.last_revolution[static_cast<size_t>(j)];
    EXPECT_EQ(x.t, b.t(j)) << j;
    for (size_t i = 0; i < x.node_displacement.size(); ++i) {
      for (int k = 0; k < 2; ++k)
        EXPECT_EQ(x.node_displacement[i][k], b.measured(j, 2 * static_cast<Eigen::Index>(i) + k));
    }
    EXPECT_EQ(x.omega, b.measured(j, b.measured.cols() - 1)) << j;
  }
}

// run_transient on a PlanarSliderCrank is the planar run to t_end with the
// rod's checks: its samples equally spaced from the start, at most dt
// apart, the last at t_end (a span of 2.5 dt: 3 intervals of 5/6 dt), each the
// sample of the planar run's state there (the crank speed and the nodes'
// displacements equal to the rod's measure of it, exactly).
TEST(PlanarSliderCrank, TransientIsThePlanarRunToTheEnd) {
  const PlanarSliderCrank planar(model::planar_slider_crank(bundled("fung_chen_1997_compressor"), "slider_crank"));
  TransientOptions o;
  o.dt = 2e-4;
  o.t_end = 2.5 * o.dt;
  const TransientRun run = run_transient(planar, planar.initial_state(), o);
  ASSERT_EQ(run.status, CorotationalRun::Status::ok) << run.message;
  ASSERT_EQ(run.history.size(), 4u);
  for (size_t k = 0; k < 4; ++k) EXPECT_NEAR(run.history[k].t, o.t_end * static_cast<double>(k) / 3, 1e-15) << k;
  EXPECT_EQ(run.history.back().t, o.t_end);
  EXPECT_EQ(run.final_state.getTime(), o.t_end);
  PlanarRunOptions po;
  po.t_end = o.t_end;
  po.samples = 3;
  po.integrator = "cpodes";
  po.every_step = false;
  po.measure = [&planar](const SimTK::State& s) { return rod_measure(planar, s); };
  const PlanarRun b = run_planar_mechanism(planar.mechanism(), po);
  for (size_t k = 0; k < 4; ++k) {
    const Eigen::VectorXd v = b.measured.row(static_cast<Eigen::Index>(k)).transpose();
    EXPECT_EQ(v(v.size() - 1), run.history[k].omega) << k;
    EXPECT_EQ(v(v.size() - 2), run.history[k].node_displacement.back()[1]) << k;
  }
  EXPECT_EQ(run.energy_balance_residual, b.energy_balance_residual);
  EXPECT_GT(run.gross_work, 0);
}

// And back: a state of the planar mechanism, as a corotational state, is
// the corotational mechanism's, and maps onto the planar one again
// unchanged (its slider's travel to rounding).
TEST(PlanarSliderCrank, PlanarStateMapsBackToTheCorotationalOne) {
  const model::MechanismSpec spec = bundled("fung_chen_1997_compressor");
  const CorotationalSliderCrank c(model::make_section(spec), corotational_options(spec));
  const PlanarSliderCrank planar(model::planar_slider_crank(spec, "slider_crank"));
  const PlanarMechanism& p = planar.mechanism();
  PlanarRunOptions o;
  o.t_end = 0.004;
  o.samples = 1;
  const SimTK::State sp = run_planar_mechanism(p, o).final_state;
  p.system().realize(sp, SimTK::Stage::Acceleration);  // a copy keeps no realization
  const model::MechanismState record = p.state_record(sp);
  const model::CorotationalStart start = model::corotational_start(record, p.spec());
  const SimTK::State sc = state_from(c, start);
  c.system().realize(sc, SimTK::Stage::Acceleration);
  const SliderCrankSample a = planar.sample(sp);
  expect_same_sample(a, c.sample(sc), tolerance(planar, a, model::make_section(spec)));
  const model::MechanismState again = model::slider_crank_state(start, p.spec());
  ASSERT_EQ(again.joints.size(), record.joints.size());
  for (size_t j = 0; j < record.joints.size(); ++j) {
    EXPECT_EQ(again.joints[j].name, record.joints[j].name);
    EXPECT_NEAR(again.joints[j].q, record.joints[j].q, 1e-15) << record.joints[j].name;
    EXPECT_NEAR(again.joints[j].u, record.joints[j].u, 1e-13) << record.joints[j].name;
  }
}

// What does not map is named: a mechanism without the slider-crank's
// joints, and a slider the other side lacks.
TEST(PlanarSliderCrank, WhatDoesNotMapIsNamed) {
  const model::PlanarMechanismSpec four_bar =
      model::load_planar_mechanism(std::string(FLEXCRANK_MODELS_DIR) + "/four_bar_flexible.urdf");
  model::CorotationalStart start;
  start.nodes.resize(9);
  try {
    model::slider_crank_state(start, four_bar);
    ADD_FAILURE() << "no error";
  } catch (const model::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("four_bar_flexible.urdf: a corotational state needs the slider-crank's "
                                         "joint 'crank_pin'"),
              std::string::npos)
        << e.what();
  }
  const model::PlanarMechanismSpec seed = model::planar_slider_crank(bundled("fung_chen_1997"), "seed");
  start.has_slider = true;
  EXPECT_THROW(model::slider_crank_state(start, seed), model::InputError);
  const model::PlanarMechanismSpec compressor =
      model::planar_slider_crank(bundled("fung_chen_1997_compressor"), "compressor");
  start.has_slider = false;
  try {
    model::slider_crank_state(start, compressor);
    ADD_FAILURE() << "no error";
  } catch (const model::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("start state: slider missing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flexcrank::simbody
