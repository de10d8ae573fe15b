// The periodic steady state of a planar mechanism (run_planar_steady): a
// damped pendulum under a periodic torque, whose transient decays by the
// closed form's multiplier per period, and whose error estimate is checked
// against a steady state converged much further; and an unbalanced crank
// under a motor, periodic in its angle, whose transient decays by its own
// closed form's multiplier per turn.
#include <cmath>
#include <cstdio>
#include <string>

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

PlanarRun steady(double tolerance, int samples = 90) {
  const PlanarMechanism m(model::parse_planar_mechanism(kPendulum, "pendulum.urdf"));
  PlanarRunOptions o;
  o.samples = samples;
  PlanarSteadyOptions so;
  so.tolerance = tolerance;
  return run_planar_steady(m, o, so);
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

// The estimate is honest: the distance from the steady state at 1e-6 to one
// converged to 1e-9, measured the same way (the largest change of the
// angle or speed relative to its swing), is within the estimate (measured
// 3.4e-7 against 9.5e-7: the period's largest change overstates the
// decaying part a little) and not far below it.
TEST(PlanarSteady, ErrorEstimateBoundsTheDistanceToTheSteadyState) {
  const PlanarRun coarse = steady(1e-6), fine = steady(1e-9);
  double distance = 0;
  for (const Eigen::MatrixXd* x : {&coarse.q, &coarse.u}) {
    const Eigen::MatrixXd& f = x == &coarse.q ? fine.q : fine.u;
    const Eigen::VectorXd now = f.col(1), before = x->col(1);  // the pendulum's pin
    const double swing = (now.array() - now.mean()).abs().maxCoeff();
    distance = std::max(distance, (now - before).cwiseAbs().maxCoeff() / swing);
  }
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

}  // namespace
}  // namespace flexcrank::simbody
