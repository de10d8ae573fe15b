// Flexible links of a planar mechanism: a welded cantilever settling under
// gravity to its static deflection, the rigid limits of the bundled arm
// with a flexible forearm and of the four-bar with a flexible coupler (the
// difference to the rigid mechanism falls like 1 / E), and the energy
// balance with the beams' strain energy and damping.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/planar_mechanism.h"
#include "support.h"

namespace flexcrank::simbody {
namespace {

using flexcrank::testing::bundled_text;

void replace(std::string& text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

PlanarRun run(const PlanarMechanism& m, double t_end, int samples, double accuracy) {
  PlanarRunOptions o;
  o.t_end = t_end;
  o.samples = samples;
  o.accuracy = accuracy;
  return run_planar_mechanism(m, o);
}

// A cantilever welded to the world under its own weight w = rho A g, damped
// near critically in its first mode (rayleigh_beta = 2 / omega_1): after
// 1 s every mode has decayed below 1e-10 and the tip rests at the
// Timoshenko deflection w L^4 / (8 EI) + w L^2 / (2 kappa G A).
TEST(PlanarFlexible, CantileverSettlesToItsStaticDeflection) {
  const double L = 0.4, E = 7e9, rho = 2500, A = 1e-3, I = 2e-9, g = 9.81, nu = 0.3, kappa = 0.85;
  const std::string xml =
      "<robot name='c'><link name='world'/><gravity g='9.81'/><link name='beam'><flexible length='0.4' "
      "elements='4' youngs_modulus='7e9' density='2500' area='1e-3' second_moment='2e-9' rayleigh_beta='0.038'/>"
      "</link><joint name='clamp' type='fixed'><parent link='world'/><child link='beam'/></joint></robot>";
  const PlanarMechanism m(model::parse_planar_mechanism(xml, "cantilever.urdf"));
  const PlanarRun r = run(m, 1, 10, 1e-10);
  const CorotationalBeam& beam = *m.beams().at(0);
  const double w = rho * A * g, G = E / (2 * (1 + nu));
  const double static_tip = w * std::pow(L, 4) / (8 * E * I) + w * L * L / (2 * kappa * G * A);
  const CorotationalBeam::NodeState tip = beam.node_state(r.final_state, beam.nodes() - 1);
  // The deflection is 1.4% of the length: the corotational beam's
  // large-rotation terms change it by a relative ~(deflection / L)^2 ~ 2e-4
  // (measured -1.6e-4), which the linear formula does not have.
  EXPECT_NEAR(-tip.position[1], static_tip, 5e-4 * static_tip);
  EXPECT_NEAR(tip.velocity.norm(), 0, 1e-8);
  EXPECT_LE(r.energy_balance_residual, 1e-6 * r.gross_work);
  // At rest the clamp carries the weight: the first sub-element's end
  // moment at the root is w L^2 / 2 whichever nodal masses the element
  // lumps (they sum moments of a linear load exactly), to the same
  // ~(deflection / L)^2 of the large-rotation terms (measured -7.8e-5);
  // its shear is w L less the weight the root node carries itself, a sixth
  // of its element's (Simpson's weights of the 3-node element's masses);
  // its axial force is the weight outboard times the sine of its small
  // chord angle (measured 3.1e-3 w L).
  const PlanarRun::BeamSamples& at = r.sections.at(0);
  const Eigen::Index last = r.t.size() - 1;
  ASSERT_EQ(at.N.cols(), 8);  // 4 three-node elements: 8 sub-elements
  const double root = w * L * L / 2;
  EXPECT_NEAR(std::abs(at.M_a(last, 0)), root, 5e-4 * root);
  const double shear = w * L * (1 - 1.0 / 24);
  EXPECT_NEAR(std::abs(at.Q(last, 0)), shear, 5e-4 * shear);
  EXPECT_LT(std::abs(at.N(last, 0)), 0.01 * w * L);
  // The root carries the largest moment, so the largest stress: at least
  // the bending stress M c / I there (c = h / 2, h = sqrt(12 I / A)).
  const double c = std::sqrt(12 * I / A) / 2;
  EXPECT_EQ(r.beams.at(0).element, 1);
  EXPECT_GE(at.stress(last), root * c / I * (1 - 5e-4));
  EXPECT_LE(at.stress(last), r.beams.at(0).stress);
}

// A flexible pendulum of `kBeam` on a pin about (0 0 axis), released
// horizontally under gravity.
const char* kBeam =
    "<flexible length='0.4' elements='4' youngs_modulus='7e9' density='2500' area='1e-3' second_moment='2e-9' "
    "rayleigh_beta='1e-4'/>";

std::string flexible_pendulum(const char* axis) {
  return std::string("<robot name='p'><link name='world'/><gravity g='9.81'/><link name='beam'>") + kBeam +
         "</link><joint name='pivot' type='continuous'><parent link='world'/><child link='beam'/><axis xyz='0 0 " +
         axis + "'/></joint></robot>";
}

// A pin about -z is the pin about +z counted the other way: the same
// motion, the coordinate and speed of the opposite sign (to the
// integrator's accuracy: 1e-10 per step, ~1e-8 over the run; measured
// 5.8e-11 rad, 2.1e-8 rad/s of ~10, and the tips 1.1e-13 m apart).
TEST(PlanarFlexible, PinAboutMinusZMirrorsThePinAboutPlusZ) {
  const PlanarMechanism plus(model::parse_planar_mechanism(flexible_pendulum("1"), "plus.urdf"));
  const PlanarMechanism minus(model::parse_planar_mechanism(flexible_pendulum("-1"), "minus.urdf"));
  const PlanarRun a = run(plus, 0.3, 6, 1e-10), b = run(minus, 0.3, 6, 1e-10);
  const Eigen::Index last = a.t.size() - 1;
  EXPECT_LT(a.q(last, 0), -1);  // rad: it falls clockwise, about +z negative (measured -1.52)
  EXPECT_LT((a.q.col(0) + b.q.col(0)).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((a.u.col(0) + b.u.col(0)).cwiseAbs().maxCoeff(), 1e-7);  // rad/s, of a few
  const CorotationalBeam &ba = *plus.beams().at(0), &bb = *minus.beams().at(0);
  const SimTK::Vec2 tip_a = ba.node_state(a.final_state, ba.nodes() - 1).position;
  const SimTK::Vec2 tip_b = bb.node_state(b.final_state, bb.nodes() - 1).position;
  EXPECT_LT((tip_a - tip_b).norm(), 1e-9);    // m
  EXPECT_GT(a.beams.at(0).deflection, 1e-5);  // m: the beam bends as it falls
}

// A flexible link on a frictionless guide inclined at 30 degrees: the node
// on the guide keeps its orientation (a clamped carriage), gravity's
// component across the guide bends the beam, and along the guide nothing
// but gravity acts, so the system's momentum along it is -M g sin(30) t
// however the beam vibrates (measured to 2e-14 of M g t: a BDF method
// keeps linear invariants; the bound allows any integrator's 1e-8).
TEST(PlanarFlexible, LinkOnASliderGainsGravitysMomentumAlongTheGuide) {
  const std::string xml =
      std::string("<robot name='s'><link name='world'/><gravity g='9.81'/><link name='beam'>") + kBeam +
      "</link><joint name='guide' type='prismatic'><parent link='world'/><child link='beam'/>"
      "<axis xyz='0.8660254037844386 0.5 0'/><limit lower='-100' upper='100' effort='0' velocity='0'/></joint>"
      "</robot>";
  const PlanarMechanism m(model::parse_planar_mechanism(xml, "slider.urdf"));
  const double t = 0.3, M = 2500 * 1e-3 * 0.4, g = 9.81;
  const PlanarRun r = run(m, t, 6, 1e-10);
  const SimTK::Vec3 P = m.matter().calcSystemMomentumAboutGroundOrigin(r.final_state)[1];
  const double along = P[0] * std::sqrt(0.75) + P[1] * 0.5, across = -P[0] * 0.5 + P[1] * std::sqrt(0.75);
  EXPECT_NEAR(along, -M * g * 0.5 * t, 1e-8 * M * g * t);
  EXPECT_GT(std::abs(across), 1e-6);          // kg m/s: the beam's vibration across the guide
  EXPECT_GT(r.beams.at(0).deflection, 1e-4);  // m
  // The carriage slides down the guide, about g sin(30) t^2 / 2 = 0.22 m
  // (measured 0.2197: the beam's vibration moves it too).
  EXPECT_NEAR(r.q(r.t.size() - 1, 0), -g * 0.5 * t * t / 2, 0.01);
  EXPECT_LE(r.energy_balance_residual, 1e-6 * r.gross_work);
}

// The bundled arm's forearm made 1, 4 and 16 times stiffer: its joint
// angles after half a period approach the rigid arm's (same mass, centre
// of mass and moment of inertia, the sections' rotary inertia rho I L
// included) like 1 / E, so each fourfold stiffening divides the
// difference by about 4.
TEST(PlanarFlexible, ArmApproachesItsRigidLimitLikeOneOverE) {
  const std::string flexible = bundled_text("two_link_arm_flexible");
  std::string rigid = flexible;
  const std::string beam =
      "<flexible length=\"0.4\" elements=\"4\" youngs_modulus=\"7e9\" density=\"2500\" area=\"1e-3\"\n"
      "              second_moment=\"2e-9\" rayleigh_beta=\"1e-4\"/>";
  replace(rigid, beam,
          "<inertial><origin xyz=\"0.2 0 0\"/><mass value=\"1\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" "
          "iyz=\"0\" izz=\"0.013335333333333333\"/></inertial>");
  const double t = 0.5;
  const PlanarRun r0 = run(PlanarMechanism(model::parse_planar_mechanism(rigid, "rigid.urdf")), t, 1, 1e-10);
  double previous = 0;
  for (const char* E : {"7e9", "2.8e10", "1.12e11"}) {
    std::string text = flexible;
    replace(text, "youngs_modulus=\"7e9\"", std::string("youngs_modulus=\"") + E + "\"");
    const PlanarRun r = run(PlanarMechanism(model::parse_planar_mechanism(text, "flexible.urdf")), t, 1, 1e-10);
    const double d = std::abs(r.q(1, 0) - r0.q(1, 0)) + std::abs(r.q(1, 1) - r0.q(1, 1));
    if (previous > 0) {
      // 1 / E gives 4 (measured 3.97 and 3.99); the vibration excited at the
      // start and its phase at t could move it, hence 3.5 .. 4.5.
      EXPECT_GT(previous / d, 3.5) << E;
      EXPECT_LT(previous / d, 4.5) << E;
    }
    previous = d;
  }
  // rad: 1.0e-2 at E, 6.3e-4 at 16 E (measured).
  EXPECT_LT(previous, 1e-3);
}

// The bundled arm: joint torques, joint and beam damping, gravity and the
// beam's strain energy close the balance (CPodes at 1e-10: ~1e-10 of the
// gross work measured).
TEST(PlanarFlexible, BundledArmBalancesItsEnergy) {
  const PlanarMechanism m(
      model::load_planar_mechanism(std::string(FLEXCRANK_MODELS_DIR) + "/two_link_arm_flexible.urdf"));
  const PlanarRun r = run(m, 1, 20, 1e-10);
  const Eigen::Index last = r.t.size() - 1;
  EXPECT_GT(r.ledger(last, 4), 0);  // the beam dissipates
  EXPECT_GT(r.beams.at(0).stress, 0);
  EXPECT_GT(r.beams.at(0).deflection, 0);
  EXPECT_LE(r.energy_balance_residual, 1e-6 * r.gross_work);
}

// The flexible link of `spec` as a rigid link of the same mass, centre of
// mass and moment of inertia (the sections' rotary inertia rho I L
// included), or with its Young's modulus times `stiffer`.
model::PlanarMechanismSpec with_coupler(model::PlanarMechanismSpec spec, const std::string& link, double stiffer) {
  for (model::PlanarLink& l : spec.links) {
    if (l.name != link) continue;
    if (stiffer > 0) {
      l.beam.E *= stiffer;
      l.beam.rayleigh_beta /= std::sqrt(stiffer);
    } else {
      l.flexible = false;
      l.izz += l.beam.rho * l.beam.I * l.beam.length;
    }
  }
  return spec;
}

// The bundled four-bar's coupler made 1, 4 and 16 times stiffer, its
// damping 1 / sqrt(E) as strong so that each mode keeps its damping ratio:
// over a quarter turn the joints approach the rigid four-bar's (the coupler
// of the same mass, centre of mass and inertia). The coupler's angle at its
// root is the beam's slope there, like 1 / E; the rocker's angle follows
// the chord's length, whose stretch goes like 1 / E and whose bending
// shortening like 1 / E^2 (it dominates at E: the rocker's difference falls
// by 17 and then 30). The loop closes at the beam's tip.
TEST(PlanarFlexible, FourBarApproachesItsRigidLimitLikeOneOverE) {
  const model::PlanarMechanismSpec spec =
      model::load_planar_mechanism(std::string(FLEXCRANK_MODELS_DIR) + "/four_bar_flexible.urdf");
  const double t = M_PI / 40;  // a quarter turn at 20 rad/s
  const int samples = 40;      // the largest difference over them bounds the vibration's phase
  const PlanarRun r0 = run(PlanarMechanism(with_coupler(spec, "coupler", 0)), t, samples, 1e-10);
  const Eigen::Index rocker = 1, coupler = 2;
  auto largest = [&r0](const PlanarRun& r, Eigen::Index j) { return (r.q.col(j) - r0.q.col(j)).cwiseAbs().maxCoeff(); };
  double previous_coupler = 0, previous_rocker = 0;
  for (double stiffer : {1.0, 4.0, 16.0}) {
    const PlanarMechanism m(with_coupler(spec, "coupler", stiffer));
    const PlanarRun r = run(m, t, samples, 1e-10);
    EXPECT_TRUE(m.loops_through_beams());
    EXPECT_LT(r.max_loop_residual, 1e-8);
    const double dc = largest(r, coupler), dr = largest(r, rocker);
    if (previous_coupler > 0) {
      // 1 / E gives 4 (measured 3.92 and 4.05); the vibration's phase at the
      // samples moves it, hence 3.5 .. 4.5.
      EXPECT_GT(previous_coupler / dc, 3.5) << stiffer;
      EXPECT_LT(previous_coupler / dc, 4.5) << stiffer;
      EXPECT_GT(previous_rocker / dr, 3.5) << stiffer;
    }
    previous_coupler = dc;
    previous_rocker = dr;
  }
  // rad: 2.8e-2 at E, 1.8e-3 at 16 E (measured).
  EXPECT_LT(previous_coupler, 3e-3);
}

// The bundled flexible four-bar over a turn: the drive's work, gravity, the
// beam's strain energy and damping close the balance.
TEST(PlanarFlexible, FourBarBalancesItsEnergy) {
  const PlanarMechanism m(model::load_planar_mechanism(std::string(FLEXCRANK_MODELS_DIR) + "/four_bar_flexible.urdf"));
  const PlanarRun r = run(m, 2 * M_PI / 20, 20, 1e-10);
  EXPECT_GT(r.ledger(r.t.size() - 1, 4), 0);  // the beam dissipates
  EXPECT_GT(r.beams.at(0).deflection, 0);
  EXPECT_LE(r.energy_balance_residual, 1e-6 * r.gross_work);
}

// One 2-node element closing the four-bar: the chord that assembly holds
// its last node with is three equations in the plane (a weld's six made
// the assembler refuse it: more equations than the five coordinates). The
// straight coupler puts the rocker where the rigid four-bar's assembly
// does, to the assembly's tolerance (1e-10 of the size).
TEST(PlanarFlexible, OneTwoNodeElementClosesTheFourBar) {
  const model::PlanarMechanismSpec spec = testing::two_node_four_bar(1);
  const PlanarMechanism flexible(spec);
  const PlanarMechanism rigid(model::parse_planar_mechanism(bundled_text("four_bar"), "four_bar.urdf"));
  const SimTK::State a = flexible.assembled_state(), b = rigid.assembled_state();
  ASSERT_EQ(flexible.spec().joints[1].name, "rocker_pivot");
  ASSERT_EQ(rigid.spec().joints[1].name, "rocker_pivot");
  EXPECT_NEAR(flexible.q(a, 1), rigid.q(b, 1), 1e-9);
  EXPECT_LT(flexible.loop_residuals(a)[0], 1e-10 * spec.size);
}

}  // namespace
}  // namespace flexcrank::simbody
