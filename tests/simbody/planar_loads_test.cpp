// Drives and loads of a planar mechanism: a motor, effort tables by time
// and by angle, joint damping and Coulomb friction, each against a closed
// form, and the energy ledger's balance with all of them and gravity.
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/planar_mechanism.h"
#include "support/four_bar.h"
#include "support/incline.h"
#include "support/rigid_slider_crank.h"

namespace flexcrank::simbody {
namespace {

// RK-Merson at 1e-10 keeps these smooth one-coordinate motions within
// ~1e-9 of their closed forms over a few time constants.
constexpr double kAccuracy = 1e-10;
constexpr double kClosedFormTolerance = 1e-8;
// The ledger's z states are integrated under the same error control as the
// motion: at 1e-10 its balance holds to about 1e-10 of the gross work
// (measured 4e-11 on the bundled four-bar, 7e-11 on the arm below over two
// periods); 1e-6 is the goal.
constexpr double kBalanceTolerance = 1e-6;

// One link on a joint from the world: a pin (izz about the axis, the centre
// of mass on it) or a slider along x; `extra` goes inside the joint.
std::string one_link_xml(const char* type, double mass, double izz, const std::string& extra) {
  return std::string("<robot name='one'><link name='world'/><link name='body'><inertial><mass value='") +
         std::to_string(mass) + "'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='" + std::to_string(izz) +
         "'/></inertial></link><joint name='j' type='" + type +
         "'><parent link='world'/><child link='body'/><axis xyz='" +
         (std::string(type) == "prismatic" ? "1 0 0'/><limit lower='-100' upper='100' effort='0' velocity='0"
                                           : "0 0 1") +
         "'/>" + extra + "</joint></robot>";
}

PlanarRun run(const PlanarMechanism& m, double t_end, int samples) {
  PlanarRunOptions o;
  o.t_end = t_end;
  o.samples = samples;
  o.accuracy = kAccuracy;
  return run_planar_mechanism(m, o);
}

void replace(std::string& text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

// J u' = T (1 - u / w) - c u from u0: u = u_inf + (u0 - u_inf) e^(-t / tau)
// with k = T / w + c, u_inf = T / k, tau = J / k.
TEST(PlanarLoads, MotorWithDampingSpinsUpLikeItsClosedForm) {
  const double J = 0.5, T = 2, w = 4, c = 0.25, u0 = 1;
  const PlanarMechanism m(model::parse_planar_mechanism(
      one_link_xml("continuous", 1, J, "<drive stall_torque='2' free_speed='4' speed='1'/><dynamics damping='0.25'/>"),
      "motor.urdf"));
  const double k = T / w + c, u_inf = T / k, tau = J / k;
  const PlanarRun r = run(m, 2, 20);
  EXPECT_EQ(m.degrees_of_freedom(), 1);  // the motor's joint is free
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    const double t = r.t(i), e = std::exp(-t / tau);
    EXPECT_NEAR(r.u(i, 0), u_inf + (u0 - u_inf) * e, kClosedFormTolerance) << t;
    EXPECT_NEAR(r.q(i, 0), u_inf * t + (u0 - u_inf) * tau * (1 - e), kClosedFormTolerance) << t;
    EXPECT_NEAR(r.drive_force(i), T * (1 - r.u(i, 0) / w), 1e-12) << t;
  }
  EXPECT_LE(r.energy_balance_residual, kBalanceTolerance * r.gross_work);
}

// A slider pushed by a motor against Coulomb friction f settles where the
// motor's law meets it: u = w (1 - f / T) (the tanh is 1 to rounding there).
TEST(PlanarLoads, SliderAgainstCoulombFrictionSettlesAtTheMotorsBalance) {
  const double T = 10, w = 1, f = 4;
  const PlanarMechanism m(model::parse_planar_mechanism(
      one_link_xml("prismatic", 2, 0, "<drive stall_torque='10' free_speed='1'/><dynamics friction='4'/>"),
      "slider.urdf"));
  // Time constant m w / T = 0.2 s: settled to e^-25 after 5 s.
  const PlanarRun r = run(m, 5, 10);
  EXPECT_EQ(r.u(0, 0), 0);  // from rest
  EXPECT_NEAR(r.u(r.t.size() - 1, 0), w * (1 - f / T), kClosedFormTolerance);
  EXPECT_GT(r.ledger(r.t.size() - 1, 3), 0);  // friction dissipates
  EXPECT_LE(r.energy_balance_residual, kBalanceTolerance * r.gross_work);
}

// A torque ramp 2 t N m (a table by time 0 -> 1 N m over [0, 0.5) s) on a
// free wheel of inertia J: u = t^2 / J, q = t^3 / (3 J) until 0.5 s.
// A block sliding down a guide inclined at 30 degrees against Coulomb
// friction of coefficient 0.2: the guide's normal force is its weight's
// component m g cos(30) across the guide, and once the speed is far above
// the regularisation's 1e-5 m/s it accelerates at g (sin(30) - 0.2
// cos(30)). Through the regularised start, where friction is weaker, it
// gains a little speed (measured 2.9e-6 m/s of 3.2 and 2.9e-6 m of 1.6).
// The Velocity-stage normal force equals the component across the guide
// of Simbody's mobilizer reaction (an Acceleration-stage solve) to
// rounding (measured: equal; the friction along it to 2e-15 N).
TEST(PlanarLoads, BlockOnAnInclineSlidesAgainstFrictionProportionalToItsWeight) {
  const double m = 2, g = 9.81, mu = 0.2, t = 1, c = std::sqrt(0.75);
  const PlanarMechanism mech(model::parse_planar_mechanism(flexcrank::testing::incline_xml(), "incline.urdf"));
  const PlanarRun r = run(mech, t, 4);
  const double a = -g * (0.5 - mu * c);
  const Eigen::Index last = r.t.size() - 1;
  EXPECT_NEAR(r.u(last, 0), a * t, 1e-4);
  EXPECT_NEAR(r.q(last, 0), a * t * t / 2, 1e-4);
  const SimTK::State& s = r.final_state;
  const double N = mech.guide_normal_force(s, 0);
  EXPECT_NEAR(N, m * g * c, 1e-12 * m * g);
  const SimTK::Vec2 R = mech.joint_reaction(s, 0);
  EXPECT_NEAR(-0.5 * R[0] + c * R[1], N, 1e-9 * m * g);
  EXPECT_NEAR(c * R[0] + 0.5 * R[1], mu * N, 1e-9 * m * g);  // up the slope, against the motion
  EXPECT_GT(r.ledger(last, 3), 0);
  EXPECT_LE(r.energy_balance_residual, kBalanceTolerance * r.gross_work);
}

// A slider-crank with a flexible rod pinned to a piston on a frictional
// guide: the guide's normal force, from the piston's and the rod tip's
// weights and the beam's force on its tip (Velocity stage), equals
// Simbody's mobilizer reaction across the guide (Acceleration stage) to
// rounding (measured: equal, 4.6 N), and the ledger balances with the
// friction it scales (CPodes at the default 1e-10: 2.6e-10 of the gross
// work).
TEST(PlanarLoads, FlexibleRodsPistonRubsInProportionToItsGuidesNormalForce) {
  const std::string xml =
      "<robot name='sc'><link name='world'/><gravity g='9.81'/><link name='crank'><inertial><origin "
      "xyz='0.025 0 0'/><mass value='0.5'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='1e-4'/>"
      "</inertial></link><joint name='drive' type='continuous'><parent link='world'/><child link='crank'/><axis "
      "xyz='0 0 1'/><drive speed='30'/></joint><link name='rod'><flexible length='0.2' elements='2' "
      "youngs_modulus='7e9' density='2700' area='1e-4' second_moment='1e-10' rayleigh_beta='1e-4'/></link>"
      "<joint name='big_end' type='continuous'><parent link='crank'/><child link='rod'/><origin xyz='0.05 0 0'/>"
      "<axis xyz='0 0 1'/></joint><link name='piston'><inertial><mass value='0.3'/><inertia ixx='0' ixy='0' "
      "ixz='0' iyy='0' iyz='0' izz='0'/></inertial></link><joint name='guide' type='prismatic'><parent "
      "link='world'/><child link='piston'/><origin xyz='0.25 0 0'/><axis xyz='1 0 0'/><limit lower='-1' upper='1' "
      "effort='0' velocity='0'/><dynamics friction='0' friction_coefficient='0.1' "
      "friction_speed='0.01'/></joint><loop_joint "
      "name='wrist' type='pin' link1='piston' point1='0 0' link2='rod' point2='0.2 0'/></robot>";
  const PlanarMechanism m(model::parse_planar_mechanism(xml, "slider_crank.urdf"));
  PlanarRunOptions o;
  o.t_end = 0.37 * 2 * M_PI / 30;
  o.samples = 4;
  const PlanarRun r = run_planar_mechanism(m, o);
  const size_t guide = m.spec().joint_index("guide");
  const double N = m.guide_normal_force(r.final_state, guide);
  EXPECT_GT(std::abs(N), 1);  // N: the rod pushes the piston across the guide
  EXPECT_NEAR(m.joint_reaction(r.final_state, guide)[1], N, 1e-8 * std::abs(N));
  const Eigen::Index last = r.t.size() - 1;
  EXPECT_GT(r.ledger(last, 3), 0);
  EXPECT_LE(r.energy_balance_residual, kBalanceTolerance * r.gross_work);

  // The same guide's normal force as its reaction, solved with the friction
  // it scales (GuideNormal::reaction), at the same state (the two systems
  // have the same layout): equal to rounding (measured 2e-16 of N);
  // and over the same run, equal to the integrator's error (CPodes at
  // 1e-10, each component held to 1e-10 of its largest value: 1.9e-8 of
  // N, which is an acceleration-level quantity; the friction's work 1e-11
  // relative).
  const PlanarMechanism by_reaction(model::parse_planar_mechanism(xml, "slider_crank.urdf"), GuideNormal::reaction);
  SimTK::State same = by_reaction.system().getDefaultState();
  same.setTime(r.final_state.getTime());
  same.updY() = r.final_state.getY();
  by_reaction.system().realize(same, SimTK::Stage::Acceleration);
  EXPECT_NEAR(by_reaction.guide_normal_force(same, guide), N, 1e-13 * std::abs(N));
  const PlanarRun rr = run_planar_mechanism(by_reaction, o);
  EXPECT_NEAR(by_reaction.guide_normal_force(rr.final_state, guide), N, 1e-7 * std::abs(N));
  EXPECT_NEAR(rr.ledger(last, 3), r.ledger(last, 3), 1e-9 * r.ledger(last, 3));
}

// A rigid slider-crank under gravity whose piston rubs with 0.5 N plus 0.3
// of its guide's normal force: the rod's force on the piston, which needs
// the accelerations, and the friction changes it. The normal force the
// friction law used equals the reaction Simbody finds across the guide
// after the step (to rounding: the reaction is affine in the friction), and
// the weight and the rod's pin force on the piston balance it (the piston
// does not accelerate across the guide; the pin force from the loop's
// multipliers, another path through Simbody): both measured 3e-16 of N.
// Leaving out the friction's share of N (K = 0 in the solve) fails both by
// 7% of N. The ledger balances with the friction's work (RK-Merson, the
// default for rigid links, at 1e-10: 1.1e-10 of the gross work).
TEST(PlanarLoads, RigidRodsPistonRubsInProportionToItsGuidesReaction) {
  const PlanarMechanism m(model::parse_planar_mechanism(testing::rigid_slider_crank_xml(), "rigid_slider_crank.urdf"));
  PlanarRunOptions o;
  o.t_end = 0.37 * 2 * M_PI / 30;
  o.samples = 4;
  const PlanarRun r = run_planar_mechanism(m, o);
  const size_t guide = m.spec().joint_index("guide");
  const SimTK::State& s = r.final_state;
  const double N = m.guide_normal_force(s, guide);
  EXPECT_GT(std::abs(N), 1);
  EXPECT_NEAR(m.joint_reaction(s, guide)[1], N, 1e-10 * std::abs(N));
  const double weight = 0.3 * 9.81;
  EXPECT_NEAR(N, weight - m.loop_reaction(s, 0)[1], 1e-10 * std::abs(N));
  const PlanarMechanism::JointLoad l = m.joint_load(s, guide);
  EXPECT_NEAR(l.friction, -(0.5 + 0.3 * std::abs(N)) * std::tanh(m.u(s, guide) / 0.01), 1e-12 * std::abs(N));
  const Eigen::Index last = r.t.size() - 1;
  EXPECT_GT(r.ledger(last, 3), 0);
  EXPECT_LE(r.energy_balance_residual, kBalanceTolerance * r.gross_work);
}

TEST(PlanarLoads, TimeTableRampsAFreeWheel) {
  const double J = 0.2;
  const PlanarMechanism m(model::parse_planar_mechanism(
      one_link_xml("continuous", 1, J, "<effort_table by='time' period='1' time='0 0.5' effort='0 1'/>"), "ramp.urdf"));
  const PlanarRun r = run(m, 0.5, 5);
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    const double t = r.t(i);
    EXPECT_NEAR(r.u(i, 0), t * t / J, kClosedFormTolerance) << t;
    EXPECT_NEAR(r.q(i, 0), t * t * t / (3 * J), kClosedFormTolerance) << t;
  }
  // All the work went into kinetic energy: J u^2 / 2 at 0.5 s.
  const double u = 0.25 / J;
  EXPECT_NEAR(r.ledger(r.t.size() - 1, 1), J * u * u / 2, 1e-9);
}

// The same ramp against a URDF effort limit of 0.5 N m: crossed at
// t = 0.25 s, reported at the first sample after it (samples every 0.1 s).
TEST(PlanarLoads, EffortTableAboveTheJointsEffortLimitIsACrossing) {
  const PlanarMechanism m(
      model::parse_planar_mechanism(one_link_xml("continuous", 1, 0.2,
                                                 "<limit effort='0.5' velocity='0'/>"
                                                 "<effort_table by='time' period='1' time='0 0.5' effort='0 1'/>"),
                                    "limited.urdf"));
  const PlanarRun r = run(m, 0.5, 5);
  ASSERT_EQ(r.crossings.size(), 1u);
  EXPECT_EQ(r.crossings[0].what, "effort");
  EXPECT_NEAR(r.crossings[0].t, 0.3, 1e-12);
  EXPECT_NEAR(r.crossings[0].value, 0.6, 1e-12);
}

// A link of mass m spun at a constant omega about a pin, its centre of
// mass at c from it, no gravity: the pin pulls it towards the axis with
// m omega^2 c, R(t) = -m omega^2 c (cos omega t, sin omega t). The state is
// exact to rounding (the speed is prescribed), so is the reaction.
TEST(PlanarLoads, SpunLinkIsPulledTowardsItsPin) {
  const double m = 2, c = 0.3, w = 5;
  const PlanarMechanism spun(model::parse_planar_mechanism(
      "<robot name='s'><link name='world'/><link name='bar'><inertial><origin xyz='0.3 0 0'/><mass value='2'/>"
      "<inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0.01'/></inertial></link><joint name='pin' "
      "type='continuous'><parent link='world'/><child link='bar'/><axis xyz='0 0 1'/><drive speed='5'/></joint>"
      "</robot>",
      "spun.urdf"));
  const PlanarRun r = run(spun, 1, 10);
  const double F = m * w * w * c;
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    const double th = w * r.t(i);
    EXPECT_NEAR(r.reaction_x(i, 0), -F * std::cos(th), 1e-9 * F) << r.t(i);
    EXPECT_NEAR(r.reaction_y(i, 0), -F * std::sin(th), 1e-9 * F) << r.t(i);
  }
}

// A bar welded to the world under gravity: the weld holds it up with m g.
TEST(PlanarLoads, WeldHoldsItsBarUpAgainstGravity) {
  const PlanarMechanism held(model::parse_planar_mechanism(
      "<robot name='h'><link name='world'/><gravity g='9.81'/><link name='bar'><inertial><origin xyz='0.5 0 0'/>"
      "<mass value='3'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0.1'/></inertial></link>"
      "<joint name='clamp' type='fixed'><parent link='world'/><child link='bar'/></joint></robot>",
      "held.urdf"));
  const PlanarRun r = run(held, 0.1, 2);
  EXPECT_NEAR(r.reaction_x(2, 0), 0, 1e-12);
  EXPECT_NEAR(r.reaction_y(2, 0), 3 * 9.81, 1e-12);
}

// The four-bar under a motor, damping and friction on its passive joints,
// an effort table by the crank's angle on the rocker, and gravity: the
// ledger closes the energy balance, and each of its parts is at work.
TEST(PlanarLoads, FourBarLedgerBalancesEveryLoad) {
  std::string xml = flexcrank::testing::four_bar_xml(0.1, 0.35, 0.3, 0.4);
  replace(xml, "<drive speed='10'/>", "<drive stall_torque='3' free_speed='20' speed='5'/>");
  replace(xml, "<robot name='four_bar'>", "<robot name='four_bar'><gravity/>");
  replace(xml, "<child link='coupler'/>",
          "<child link='coupler'/><dynamics damping='0.002' friction='0.01' friction_speed='0.05'/>");
  replace(xml, "<child link='rocker'/>",
          "<child link='rocker'/><dynamics damping='0.001'/>"
          "<effort_table by='angle' angle_deg='0 90 180 270' effort='0.1 -0.2 0.3 0'/>");
  const PlanarMechanism m(model::parse_planar_mechanism(xml, "loaded.urdf"));
  const PlanarRun r = run(m, 1, 50);
  EXPECT_EQ(m.degrees_of_freedom(), 1);  // the motor's joint is free
  const Eigen::Index last = r.t.size() - 1;
  EXPECT_GT(r.q(last, 0), 2 * M_PI);  // it turns
  EXPECT_GT(r.ledger(last, 0), 0);
  EXPECT_NE(r.ledger(last, 1), 0);
  EXPECT_GT(r.ledger(last, 2), 0);
  EXPECT_GT(r.ledger(last, 3), 0);
  EXPECT_GT(r.gross_work, 0);
  EXPECT_LE(r.energy_balance_residual, kBalanceTolerance * r.gross_work);
  // The ledger's last row is the balance at the end.
  const double in = r.ledger(last, 0) + r.ledger(last, 1) - r.ledger(last, 2) - r.ledger(last, 3);
  EXPECT_NEAR(r.energy(last) - r.energy(0), in, kBalanceTolerance * r.gross_work);
}

// The bundled arm with its drive replaced by torque tables by time on both
// joints, joint damping and friction, under gravity.
TEST(PlanarLoads, ArmUnderJointTorquesBalancesItsEnergy) {
  std::ifstream file(std::string(FLEXCRANK_MODELS_DIR) + "/two_link_arm.urdf");
  std::string xml((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  replace(xml, "<drive speed=\"2\"/>",
          "<effort_table by=\"time\" period=\"1\" time=\"0 0.25 0.5 0.75\" effort=\"20 5 -10 5\"/>"
          "<dynamics damping=\"0.05\" friction=\"0.1\" friction_speed=\"0.01\"/>");
  replace(xml, "<origin xyz=\"0.5 0 0\"/>",
          "<origin xyz=\"0.5 0 0\"/><effort_table by=\"time\" period=\"1\" time=\"0 0.5\" effort=\"2 -2\"/>"
          "<dynamics damping=\"0.02\"/>");
  const PlanarMechanism m(model::parse_planar_mechanism(xml, "arm.urdf"));
  const PlanarRun r = run(m, 2, 40);
  EXPECT_EQ(m.degrees_of_freedom(), 2);
  const Eigen::Index last = r.t.size() - 1;
  EXPECT_NE(r.ledger(last, 1), 0);
  EXPECT_GT(r.ledger(last, 2), 0);
  EXPECT_GT(r.ledger(last, 3), 0);
  EXPECT_LE(r.energy_balance_residual, kBalanceTolerance * r.gross_work);
}

}  // namespace
}  // namespace flexcrank::simbody
