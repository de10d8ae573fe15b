// The periodic steady state of a planar mechanism (run_planar_steady): a
// damped pendulum under a periodic torque, whose transient decays by the
// closed form's multiplier per period, and whose error estimate is checked
// against a steady state converged much further; and an unbalanced crank
// under a motor, periodic in its angle, whose transient decays by its own
// closed form's multiplier per turn. Shooting (PlanarSteadyOptions::shooting)
// finds the same steady states, the pendulum's unstable inward one, and a
// flexible four-bar's.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/planar_mechanism.h"

namespace flexcrank::simbody {
namespace {

// A pendulum on a crank turning at 8 pi rad/s (period 0.25 s): crank
// a = 0.2 m, bob 1 kg at c = 0.128 m from its pin (J = m c^2), damped by
// c_d = J / T. Turning with the crank it points outward, held by the
// centripetal stiffness m a c Omega^2 (frequency Omega sqrt(a / c) =
// 1.25 Omega, clear of the parametric resonances at 1 and 1.5 Omega);
// gravity, 8% of that, forces it periodically. Its linearization is a
// damped Hill equation J phi'' + c_d phi' + k(t) phi = f(t), whose two
// multipliers have the modulus exp(-c_d T / 2J) = exp(-1/2) off resonance.
const char* kPendulum =
    "<robot name='p'><link name='world'/><gravity g='9.81'/><link name='crank'><inertial><mass value='1'/>"
    "<inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0.01'/></inertial></link>"
    "<joint name='drive' type='continuous'><parent link='world'/><child link='crank'/><axis xyz='0 0 1'/>"
    "<drive speed='25.132741228718345'/></joint><link name='bob'><inertial><origin xyz='0.128 0 0'/>"
    "<mass value='1'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0'/></inertial></link>"
    "<joint name='pivot' type='continuous'><parent link='crank'/><child link='bob'/><origin xyz='0.2 0 0'/>"
    "<axis xyz='0 0 1'/><dynamics damping='0.065536'/></joint></robot>";

PlanarRun steady(double tolerance, int samples = 90, bool shooting = false, const char* xml = kPendulum) {
  const PlanarMechanism m(model::parse_planar_mechanism(xml, "pendulum.urdf"));
  PlanarRunOptions o;
  o.samples = samples;
  PlanarSteadyOptions so;
  so.tolerance = tolerance;
  so.shooting = shooting;
  return run_planar_steady(m, o, so);
}

// The largest change of the pendulum pin's angle or speed from a to b,
// relative to its swing over b (the steady state's measure).
double pin_distance(const PlanarRun& a, const PlanarRun& b) {
  double distance = 0;
  for (const Eigen::MatrixXd* x : {&a.q, &a.u}) {
    const Eigen::MatrixXd& f = x == &a.q ? b.q : b.u;
    const Eigen::VectorXd now = f.col(1), before = x->col(1);
    const double swing = (now.array() - now.mean()).abs().maxCoeff();
    distance = std::max(distance, (now - before).cwiseAbs().maxCoeff() / swing);
  }
  return distance;
}

// Transients decay by exp(-c_d T / 2J) per period (0.6065); the observed
// contraction finds it within 2% (measured 0.2%: the swings' nonlinearity
// and the sampled maximum of a decaying oscillation).
TEST(PlanarSteady, TransientDecaysByTheOscillatorsMultiplier) {
  const PlanarRun r = steady(1e-6);
  const double mu = std::exp(-0.5);
  EXPECT_NEAR(r.steady.multiplier, mu, 0.02 * mu);
  EXPECT_LE(r.steady.error_estimate, 1e-6);
  EXPECT_DOUBLE_EQ(r.steady.period, 0.25);
  EXPECT_NEAR(r.t(0), 0.25 * (r.steady.periods - 1), 1e-12);
}

// The pendulum, and the options of a run of 90 samples a period to its
// steady state.
struct PendulumSteady {
  PlanarMechanism m{model::parse_planar_mechanism(kPendulum, "pendulum.urdf")};
  PlanarRunOptions o;
  PlanarSteadyOptions so;
  PendulumSteady() { o.samples = 90; }
};

// The failure run_planar_steady ends in, or none.
std::optional<PlanarRunFailure> failure_of(const PlanarMechanism& m, const PlanarRunOptions& o,
                                           const PlanarSteadyOptions& so) {
  try {
    run_planar_steady(m, o, so);
  } catch (const PlanarRunFailure& e) {
    return e;
  }
  return std::nullopt;
}

// A measure of the caller's (PlanarRunOptions::measure) in place of the
// channels (PlanarSteadyOptions::by_measure): the bob's angle, whose
// Fourier coefficients' change decays by the same multiplier, exp(-1/2),
// within 4% (measured 0.6182, 1.9% above: the transient oscillates at no
// harmonic of the period, so the largest coefficient's change beats from
// period to period, and the observed contraction takes the slowest
// window; the channels' 0.2%). The measure is kept at every sample. A measure the
// steady state cannot use is refused: none, more speeds than values, or
// values whose count changes; one not finite fails the run.
TEST(PlanarSteady, ByMeasureTakesTheFourierChangeOfTheCallersValues) {
  const PlanarMechanism m(model::parse_planar_mechanism(kPendulum, "pendulum.urdf"));
  PlanarRunOptions o;
  o.samples = 90;
  o.measure = [&m](const SimTK::State& s) { return Eigen::VectorXd::Constant(1, m.q(s, 1)); };
  PlanarSteadyOptions so;
  so.tolerance = 1e-6;
  so.by_measure = true;
  const PlanarRun r = run_planar_steady(m, o, so);
  const double mu = std::exp(-0.5);
  EXPECT_NEAR(r.steady.multiplier, mu, 0.04 * mu);
  EXPECT_LE(r.steady.error_estimate, 1e-6);
  ASSERT_EQ(r.measured.rows(), r.q.rows());
  ASSERT_EQ(r.measured.cols(), 1);
  EXPECT_EQ(r.measured.col(0), r.q.col(1));
  so.measure_speeds = 2;
  EXPECT_THROW(run_planar_steady(m, o, so), std::invalid_argument);
  so.measure_speeds = 0;
  int calls = 0;
  o.measure = [&calls](const SimTK::State&) { return Eigen::VectorXd::Zero(++calls < 5 ? 1 : 2); };
  try {
    run_planar_steady(m, o, so);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the run's measure gave 2 values at t = "), std::string::npos) << e.what();
  }
  // A value not finite is the run's numerical failure.
  calls = 0;
  o.measure = [&calls](const SimTK::State&) { return Eigen::VectorXd::Constant(1, ++calls < 5 ? 0.0 : NAN); };
  const std::optional<PlanarRunFailure> nan = failure_of(m, o, so);
  ASSERT_TRUE(nan.has_value());
  EXPECT_EQ(nan->kind, PlanarRunFailure::Kind::non_finite);
  // The line itself, no command's name before it (each command adds its own).
  EXPECT_EQ(std::string(nan->what()).rfind("NaN or Inf in the run's measure at t = ", 0), 0u) << nan->what();
  o.measure = nullptr;
  EXPECT_THROW(run_planar_steady(m, o, so), std::invalid_argument);
}

// Exactly so.periods periods: as many as the tolerance takes are the same
// integration, the same estimate (equal: the same operations); fewer
// report their estimate, above the tolerance, without throwing; one
// period has no estimate (Inf). on_period counts every period against the
// most the run makes.
TEST(PlanarSteady, PeriodsRunsExactlyThatManyAndReportsTheEstimate) {
  PendulumSteady pendulum;
  auto& [m, o, so] = pendulum;
  so.tolerance = 1e-6;
  const PlanarRun until = run_planar_steady(m, o, so);
  std::vector<std::pair<int, int>> calls;
  so.on_period = [&calls](int done, int most) { calls.emplace_back(done, most); };
  so.periods = until.steady.periods;
  const PlanarRun exactly = run_planar_steady(m, o, so);
  EXPECT_EQ(exactly.steady.periods, until.steady.periods);
  EXPECT_EQ(exactly.steady.error_estimate, until.steady.error_estimate);
  EXPECT_EQ(exactly.q, until.q);
  ASSERT_EQ(calls.size(), static_cast<size_t>(so.periods));
  EXPECT_EQ(calls.back(), std::make_pair(so.periods, so.periods));
  so.periods = 4;
  const PlanarRun four = run_planar_steady(m, o, so);
  EXPECT_EQ(four.steady.periods, 4);
  EXPECT_GT(four.steady.error_estimate, so.tolerance);
  EXPECT_TRUE(std::isfinite(four.steady.error_estimate));
  so.periods = 1;
  EXPECT_TRUE(std::isinf(run_planar_steady(m, o, so).steady.error_estimate));
  // The same 4 periods asked to reach the tolerance: not converged, when
  // the fourth period ends.
  so.periods = 0;
  so.max_periods = 4;
  const std::optional<PlanarRunFailure> short_of = failure_of(m, o, so);
  ASSERT_TRUE(short_of.has_value());
  EXPECT_EQ(short_of->kind, PlanarRunFailure::Kind::not_converged) << short_of->what();
  EXPECT_NEAR(short_of->t, 4 * 0.25, 1e-12) << short_of->what();
  so.max_periods = 500;
  so.periods = 1;
  so.shooting = true;
  EXPECT_THROW(run_planar_steady(m, o, so), std::invalid_argument);
}

// A contraction known beforehand (shooting's monodromy, handed to its
// polishing periods) replaces the observed one in the estimate, even after
// a single change; the changes are the same integration's. A failure's
// line calls the periods what the caller names them.
TEST(PlanarSteady, KnownMultiplierGivesTheEstimateAndTheFailureNamesThePeriods) {
  PendulumSteady pendulum;
  auto& [m, o, so] = pendulum;
  so.periods = 4;
  const PlanarRun observed = run_planar_steady(m, o, so);
  so.known_multiplier = 0.25;
  const PlanarRun known = run_planar_steady(m, o, so);
  EXPECT_EQ(known.steady.change, observed.steady.change);
  EXPECT_NE(observed.steady.multiplier, 0.25);
  EXPECT_EQ(known.steady.multiplier, 0.25);
  EXPECT_DOUBLE_EQ(known.steady.error_estimate, known.steady.change * 0.25 / 0.75);
  so.periods = 2;
  EXPECT_DOUBLE_EQ(run_planar_steady(m, o, so).steady.error_estimate,
                   run_planar_steady(m, o, so).steady.change * 0.25 / 0.75);
  so.periods = 0;
  so.known_multiplier = NAN;
  so.max_periods = 3;
  so.tolerance = 1e-12;
  so.period_noun = "swings";
  const std::optional<PlanarRunFailure> short_of = failure_of(m, o, so);
  ASSERT_TRUE(short_of.has_value());
  EXPECT_NE(std::string(short_of->what()).find("not reached in 3 swings ("), std::string::npos) << short_of->what();
}

// A steady run's energy balance is its last period's, the one it reports:
// its gross work is what 4 periods from the start take more than 3 (the
// same integration, sampled at the same times: measured 8e-15 apart, 1e-9
// allowed), and its residual, measured from the period's start, is at
// most twice the whole run's (each is the largest drift of E - W from its
// value at its own start; measured 1.2e-9 J against 3.4e-9 J).
TEST(PlanarSteady, EnergyBalanceIsTheLastPeriods) {
  PendulumSteady pendulum;
  auto& [m, o, so] = pendulum;
  so.periods = 4;
  const PlanarRun steady4 = run_planar_steady(m, o, so);
  PlanarRunOptions t = o;
  t.samples = 4 * o.samples;
  t.t_end = 4 * 0.25;
  const PlanarRun four = run_planar_mechanism(m, t);
  t.samples = 3 * o.samples;
  t.t_end = 3 * 0.25;
  const PlanarRun three = run_planar_mechanism(m, t);
  const double last = four.gross_work - three.gross_work;
  EXPECT_GT(last, 0.1 * four.gross_work);
  EXPECT_NEAR(steady4.gross_work, last, 1e-9 * last);
  EXPECT_LE(steady4.energy_balance_residual, 2 * four.energy_balance_residual);
  EXPECT_LE(steady4.energy_balance_residual, 1e-6 * steady4.gross_work);
}

// The estimate is honest: the distance from the steady state at 1e-6 to one
// converged to 1e-9, measured the same way (the largest change of the
// angle or speed relative to its swing), is within the estimate (measured
// 3.4e-7 against 9.5e-7: the period's largest change overstates the
// decaying part a little) and not far below it.
TEST(PlanarSteady, ErrorEstimateBoundsTheDistanceToTheSteadyState) {
  const PlanarRun coarse = steady(1e-6), fine = steady(1e-9);
  const double distance = pin_distance(coarse, fine);
  EXPECT_LE(distance, coarse.steady.error_estimate);
  EXPECT_GT(distance, 0.1 * coarse.steady.error_estimate);
}

// An unbalanced crank under a motor: 1 kg at r = 0.1 m from its pin,
// J = 0.002 + m r^2 = 0.012 kg m^2 about it, gravity, the motor's law
// 2 (1 - w / 40) N m and joint damping c = 0.01 N m s: it settles near
// 2 / b = 33 rad/s (b = 2 / 40 + c = 0.06 N m s), its speed swinging with
// the weight's torque (m g r = 0.98 N m) turn after turn.
const char* kMotorCrank =
    "<robot name='m'><link name='world'/><gravity g='9.81'/><link name='crank'><inertial><origin xyz='0.1 0 0'/>"
    "<mass value='1'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0.002'/></inertial></link>"
    "<joint name='drive' type='continuous'><parent link='world'/><child link='crank'/><axis xyz='0 0 1'/>"
    "<drive speed='30' stall_torque='2' free_speed='40'/><dynamics damping='0.01'/></joint></robot>";

// In the crank's angle, J w dw/dtheta = 2 - b w - m g r cos(theta): a
// change dw of the speed at an angle obeys J d(w dw)/dtheta = -b dw, so
// w dw falls by exp(-b T / J) per turn of duration T, exactly to first
// order. The observed contraction finds it within 1e-4 (measured 3e-6);
// every sample lies at its angle, 2 pi (k + j / S), to 1e-12 rad; the
// last turn is periodic: the crank's energy changes over it by less than
// the estimate times the weight's swing of energy 2 m g r.
TEST(PlanarSteady, MotorsTurnsContractByTheCranksMultiplier) {
  const PlanarMechanism m(model::parse_planar_mechanism(kMotorCrank, "motor_crank.urdf"));
  PlanarRunOptions o;
  o.samples = 72;
  const PlanarRun r = run_planar_steady(m, o, PlanarSteadyOptions());
  ASSERT_TRUE(r.steady.by_angle);
  const double T = r.steady.period, mu = std::exp(-0.06 * T / 0.012);
  std::printf("motor crank: %d turns, T %.6f s, contraction %.6f against exp(-b T / J) %.6f\n", r.steady.periods, T,
              r.steady.multiplier, mu);
  EXPECT_NEAR(r.steady.multiplier, mu, 1e-4 * mu);
  EXPECT_NEAR(T, 2 * M_PI / 33.3, 0.05 * T);
  for (Eigen::Index j = 0; j <= 72; ++j) {
    EXPECT_NEAR(r.q(j, 0), 2 * M_PI * (r.steady.periods - 1 + j / 72.0), 1e-12 * r.q(72, 0)) << j;
  }
  EXPECT_LT(std::abs(r.energy(72) - r.energy(0)), r.steady.error_estimate * 2 * 9.81 * 0.1);
  EXPECT_NEAR(r.t(72) - r.t(0), T, 1e-15);
}

// Shooting: x is the pin's angle and speed (the crank's are the drive's).
// Its linearization's trace is -c_d / J at every instant, so the
// monodromy's determinant is exp(-c_d T / J) = exp(-1) on any orbit, and
// off resonance its complex pair has the modulus exp(-1/2): the steady
// state's monodromy by differences finds it to 1e-6 (measured 2e-8). It reaches the
// steady state that periods converged to 1e-9 reach, to 1e-8 of the swing
// (measured 8e-10: the two estimates, 1e-9 each, and CPodes' 1e-10), in
// 1 + 2 + its corrections + 2 periods against the 45 periods take.
TEST(PlanarSteady, ShootingReachesThePeriodsSteadyStateFromAFewPeriods) {
  const PlanarRun shot = steady(1e-9, 90, true), periods = steady(1e-9);
  std::printf("pendulum: shooting %d periods, %d corrections, multiplier %.9f; periods %d; distance %.3g\n",
              shot.steady.periods, shot.steady.newton_iterations, shot.steady.monodromy_multiplier,
              periods.steady.periods, pin_distance(shot, periods));
  ASSERT_TRUE(shot.steady.shooting);
  EXPECT_FALSE(shot.steady.polished);
  EXPECT_NEAR(shot.steady.monodromy_multiplier, std::exp(-0.5), 1e-6);
  EXPECT_LE(shot.steady.error_estimate, 1e-9);
  EXPECT_LT(pin_distance(shot, periods), 1e-8);
  EXPECT_EQ(shot.steady.periods, 1 + 2 + shot.steady.newton_iterations + 2);
  EXPECT_LT(shot.steady.periods, periods.steady.periods / 3);
}

// The same pendulum hanging inward, 0.072 m from the crank's axis: the
// centripetal force pushes it out, J phi'' + c_d phi' - m a c Omega^2 phi
// = f(t) near phi = 0, exponents lambda = (-c_d / J +- sqrt((c_d / J)^2 +
// 4 a Omega^2 / c)) / 2, the larger 29.5 / s: a multiplier exp(lambda T)
// = 1.6e3. Gravity is 1e-3 m/s^2 (1e-5 of the centripetal stiffness), so
// that the orbit is near phi = 0 and the first period from the drawn pose
// grows its distance to it 1,600-fold but still linearly (with 9.81 the
// start runs away, and Newton lands on the outward orbit, a half turn
// away). Periods would run away from it; shooting reports the unstable
// orbit with its multiplier (within 1e-3 of it; the six digits printed
// agree).
TEST(PlanarSteady, ShootingFindsTheInwardPendulumsUnstableOrbit) {
  std::string xml = kPendulum;
  xml.replace(xml.find("origin xyz='0.128 0 0'"), 22, "origin xyz='-0.128 0 0'");
  xml.replace(xml.find("g='9.81'"), 8, "g='0.001'");
  const PlanarRun r = steady(1e-9, 90, true, xml.c_str());
  const double w = 8 * M_PI, cj = 4;  // c_d / J = 1 / T
  const double lambda = (-cj + std::sqrt(cj * cj + 4 * 0.2 * w * w / 0.128)) / 2, mu = std::exp(lambda * 0.25);
  std::printf("inward pendulum: multiplier %.6g against exp(lambda T) %.6g, %d corrections\n",
              r.steady.monodromy_multiplier, mu, r.steady.newton_iterations);
  EXPECT_NEAR(r.steady.monodromy_multiplier, mu, 1e-3 * mu);
  EXPECT_LE(r.steady.error_estimate, 1e-9);
  // The inward orbit: the bob stays within 0.01 rad of phi = 0.
  EXPECT_LT(r.q.col(1).cwiseAbs().maxCoeff(), 0.01);
}

// The rigid four-bar under its speed drive has no degree of freedom besides
// it: every perturbation of x is projected back onto the loop, so its
// monodromy vanishes (below 1e-6; measured 9e-9: CPodes' noise over the
// perturbations) and one correction reaches the steady state. It would
// not if the projection moved the crank off the section (it did, before
// the drive was locked for it: a multiplier of 0.65).
TEST(PlanarSteady, ShootingHoldsTheDriveOnTheSection) {
  const PlanarMechanism m(model::load_planar_mechanism(std::string(FLEXCRANK_MODELS_DIR) + "/four_bar.urdf"));
  PlanarRunOptions o;
  o.samples = 36;
  PlanarSteadyOptions so;
  so.shooting = true;
  const PlanarRun r = run_planar_steady(m, o, so);
  EXPECT_LT(r.steady.monodromy_multiplier, 1e-6);
  EXPECT_EQ(r.steady.newton_iterations, 1);
  EXPECT_LE(r.steady.error_estimate, 1e-6);
}

// The motor's crank by shooting: x is the crank's speed on the section
// theta = 0 (its angle is the phase condition), and its 1 x 1 monodromy
// is the turns' contraction exp(-b T / J) on the steady turn (within 1e-4;
// the six digits printed agree).
// The steady turn is the one periods reach, the speed to 1e-7 of its
// swing (both estimates are 1e-8).
TEST(PlanarSteady, ShootingFindsTheMotorsSteadyTurn) {
  const PlanarMechanism m(model::parse_planar_mechanism(kMotorCrank, "motor_crank.urdf"));
  PlanarRunOptions o;
  o.samples = 72;
  PlanarSteadyOptions so;
  so.tolerance = 1e-8;
  const PlanarRun periods = run_planar_steady(m, o, so);
  so.shooting = true;
  const PlanarRun shot = run_planar_steady(m, o, so);
  ASSERT_TRUE(shot.steady.by_angle);
  const double mu = std::exp(-0.06 * shot.steady.period / 0.012);
  std::printf("motor crank by shooting: %d turns, multiplier %.6f against %.6f\n", shot.steady.periods,
              shot.steady.monodromy_multiplier, mu);
  EXPECT_NEAR(shot.steady.monodromy_multiplier, mu, 1e-4 * mu);
  const Eigen::VectorXd a = shot.u.col(0), b = periods.u.col(0);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-7 * (b.array() - b.mean()).abs().maxCoeff());
  EXPECT_NEAR(shot.steady.period, periods.steady.period, 1e-7 * periods.steady.period);
}

}  // namespace
}  // namespace flexcrank::simbody
