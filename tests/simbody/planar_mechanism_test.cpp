// Any planar mechanism of rigid links: each bundled model against its own
// closed-form kinematics and an inverse-dynamics torque computed without
// Simbody, and the checks before and during a run.
#include <cmath>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/planar_mechanism.h"
#include "support/four_bar.h"

namespace flexcrank::simbody {
namespace {

using flexcrank::testing::four_bar_xml;
using model::PlanarMechanismSpec;

// Integrator accuracy of the runs below. RK-Merson's global error over a
// turn stays within ~100x its accuracy on these smooth motions, so angles
// and travels agree with the closed forms to about 1e-8 (rad, m / m).
constexpr double kAccuracy = 1e-10;
constexpr double kKinematicTolerance = 1e-8;
// The torque's closed form below differentiates twice by finite
// differences (Richardson): about 1e-9 of its range; the run's 1e-8.
constexpr double kTorqueTolerance = 1e-6;

PlanarMechanismSpec bundled(const std::string& name) {
  return model::load_planar_mechanism(std::string(FLEXCRANK_MODELS_DIR) + "/" + name + ".urdf");
}

PlanarRun run_turns(const PlanarMechanism& m, double turns, int samples) {
  PlanarRunOptions o;
  o.t_end = turns * 2 * M_PI / std::abs(m.spec().drive.speed);
  o.samples = samples;
  o.accuracy = kAccuracy;
  return run_planar_mechanism(m, o);
}

// The difference of two angles, wrapped to (-pi, pi].
double angle_diff(double a, double b) {
  return std::remainder(a - b, 2 * M_PI);
}

size_t joint_index(const PlanarMechanismSpec& s, const std::string& name) {
  for (size_t k = 0; k < s.joints.size(); ++k)
    if (s.joints[k].name == name) return k;
  ADD_FAILURE() << "no joint " << name;
  return 0;
}

// A rigid body's pose in the plane as a function of the drive angle.
struct Pose {
  double x, y, angle;
};
using Poses = std::function<std::vector<Pose>(double)>;  // each body's centre of mass

// d f / d theta by Richardson-extrapolated central differences.
std::vector<Pose> derivative(const Poses& p, double theta) {
  auto central = [&p, theta](double h) {
    const std::vector<Pose> a = p(theta + h), b = p(theta - h);
    std::vector<Pose> d(a.size());
    for (size_t i = 0; i < a.size(); ++i) {
      d[i] = {(a[i].x - b[i].x) / (2 * h), (a[i].y - b[i].y) / (2 * h), angle_diff(a[i].angle, b[i].angle) / (2 * h)};
    }
    return d;
  };
  const std::vector<Pose> d1 = central(1e-3), d2 = central(5e-4);
  std::vector<Pose> d(d1.size());
  for (size_t i = 0; i < d.size(); ++i) {
    d[i] = {(4 * d2[i].x - d1[i].x) / 3, (4 * d2[i].y - d1[i].y) / 3, (4 * d2[i].angle - d1[i].angle) / 3};
  }
  return d;
}

// The drive torque of a one-degree-of-freedom mechanism turning at constant
// speed w, by the energy balance: tau w = dT/dt + dV/dt with
// T = w^2 J(theta) / 2, J = sum m |dp/dtheta|^2 + I (dphi/dtheta)^2, so
// tau = w^2 J'(theta) / 2 + V'(theta).
double inverse_dynamics_torque(const Poses& p, const std::vector<double>& mass, const std::vector<double>& izz,
                               double w, double gx, double gy, double theta) {
  auto J = [&](double t) {
    const std::vector<Pose> d = derivative(p, t);
    double sum = 0;
    for (size_t i = 0; i < d.size(); ++i)
      sum += mass[i] * (d[i].x * d[i].x + d[i].y * d[i].y) + izz[i] * d[i].angle * d[i].angle;
    return sum;
  };
  const double h = 1e-3;
  const double dJ = (8 * (J(theta + h / 2) - J(theta - h / 2)) - (J(theta + h) - J(theta - h))) / (6 * h);
  const std::vector<Pose> d = derivative(p, theta);
  double dV = 0;
  for (size_t i = 0; i < d.size(); ++i) dV -= mass[i] * (gx * d[i].x + gy * d[i].y);
  return 0.5 * w * w * dJ + dV;
}

// The bodies' masses and izz in the order `links` names them.
void inertia_of(const PlanarMechanismSpec& s, const std::vector<std::string>& links, std::vector<double>& mass,
                std::vector<double>& izz) {
  for (const std::string& n : links) {
    mass.push_back(s.find_link(n)->mass);
    izz.push_back(s.find_link(n)->izz);
  }
}

void expect_torque(const PlanarMechanism& m, const PlanarRun& r, const Poses& p,
                   const std::vector<std::string>& links) {
  const PlanarMechanismSpec& s = m.spec();
  std::vector<double> mass, izz;
  inertia_of(s, links, mass, izz);
  const double g = s.gravity ? s.g : 0, w = s.drive.speed;
  const double range = r.drive_force.maxCoeff() - r.drive_force.minCoeff();
  double worst = 0;
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    const double tau = inverse_dynamics_torque(p, mass, izz, w, g * s.gx, g * s.gy, w * r.t(i));
    worst = std::max(worst, std::abs(r.drive_force(i) - tau));
  }
  EXPECT_LT(worst, kTorqueTolerance * range) << "range " << range;
}

TEST(PlanarMechanism, RigidSeedSliderCrankFollowsItsClosedForm) {
  const PlanarMechanism m(bundled("rigid_slider_crank"));
  const double r = 0.0508, L = 0.254, lambda = r / L;
  const PlanarRun run = run_turns(m, 1, 72);
  EXPECT_EQ(m.degrees_of_freedom(), 0);
  const size_t pin = joint_index(m.spec(), "crank_pin");
  double worst = 0;
  for (Eigen::Index i = 0; i < run.t.size(); ++i) {
    const double theta = m.spec().drive.speed * run.t(i);
    // The rod's angle: sin phi = -lambda sin theta (B on the X axis).
    const double phi = -std::asin(lambda * std::sin(theta));
    worst = std::max(worst, std::abs(angle_diff(theta + run.q(i, static_cast<Eigen::Index>(pin)), phi)));
  }
  EXPECT_LT(worst, kKinematicTolerance);
  const Poses poses = [=](double theta) {
    const double phi = -std::asin(lambda * std::sin(theta));
    return std::vector<Pose>{
        {r * std::cos(theta) + L / 2 * std::cos(phi), r * std::sin(theta) + L / 2 * std::sin(phi), phi}};
  };
  expect_torque(m, run, poses, {"rod"});
}

TEST(PlanarMechanism, OffsetSliderCrankFollowsItsPositionEquation) {
  const PlanarMechanism m(bundled("offset_slider_crank"));
  const double r = 0.05, l = 0.2, e = 0.02;
  auto xB = [=](double theta) { return r * std::cos(theta) + std::sqrt(l * l - std::pow(r * std::sin(theta) - e, 2)); };
  const PlanarRun run = run_turns(m, 1, 72);
  const size_t guide = joint_index(m.spec(), "piston_guide");
  double worst = 0;
  for (Eigen::Index i = 0; i < run.t.size(); ++i) {
    const double theta = m.spec().drive.speed * run.t(i);
    worst = std::max(worst, std::abs(run.q(i, static_cast<Eigen::Index>(guide)) - (xB(theta) - xB(0))));
  }
  EXPECT_LT(worst, kKinematicTolerance * l);
  const Poses poses = [=](double theta) {
    const double phi = std::asin((e - r * std::sin(theta)) / l);
    const double ax = r * std::cos(theta), ay = r * std::sin(theta);
    return std::vector<Pose>{{r / 2 * std::cos(theta), r / 2 * std::sin(theta), theta},
                             {ax + l / 2 * std::cos(phi), ay + l / 2 * std::sin(phi), phi},
                             {xB(theta), e, 0}};
  };
  expect_torque(m, run, poses, {"crank", "rod", "piston"});
}

// The four-bar's rocker angle from Freudenstein's equation
// K1 cos(t4) - K2 cos(t2) + K3 = cos(t2 - t4), on the branch of `up`.
double freudenstein_rocker(double a, double b, double c, double d, double t2, bool up) {
  const double K1 = d / a, K2 = d / c, K3 = (a * a - b * b + c * c + d * d) / (2 * a * c);
  const double A = std::cos(t2) - K1 - K2 * std::cos(t2) + K3, B = -2 * std::sin(t2);
  const double C = K1 - (K2 + 1) * std::cos(t2) + K3;
  const double root = std::sqrt(B * B - 4 * A * C);
  return 2 * std::atan((-B + (up ? -1 : 1) * root) / (2 * A));
}

TEST(PlanarMechanism, FourBarFollowsFreudensteinsEquation) {
  const PlanarMechanism m(bundled("four_bar"));
  const double a = 0.1, b = 0.35, c = 0.3, d = 0.4;
  const double t4_0 = m.spec().find_joint("rocker_pivot")->yaw, t3_0 = m.spec().find_joint("crank_coupler")->yaw;
  const bool up = std::abs(angle_diff(freudenstein_rocker(a, b, c, d, 0, true), t4_0)) < 1e-9;
  ASSERT_LT(std::abs(angle_diff(freudenstein_rocker(a, b, c, d, 0, up), t4_0)), 1e-9) << "drawn pose off both branches";
  auto coupler = [=](double t2, double t4) {
    return std::atan2(c * std::sin(t4) - a * std::sin(t2), d + c * std::cos(t4) - a * std::cos(t2));
  };
  const PlanarRun run = run_turns(m, 1, 72);
  const size_t rocker = joint_index(m.spec(), "rocker_pivot"), link = joint_index(m.spec(), "crank_coupler");
  double worst = 0;
  for (Eigen::Index i = 0; i < run.t.size(); ++i) {
    const double t2 = m.spec().drive.speed * run.t(i), t4 = freudenstein_rocker(a, b, c, d, t2, up);
    worst = std::max(worst, std::abs(angle_diff(t4_0 + run.q(i, static_cast<Eigen::Index>(rocker)), t4)));
    worst =
        std::max(worst, std::abs(angle_diff(t2 + t3_0 + run.q(i, static_cast<Eigen::Index>(link)), coupler(t2, t4))));
  }
  EXPECT_LT(worst, kKinematicTolerance);
  const Poses poses = [=](double t2) {
    const double t4 = freudenstein_rocker(a, b, c, d, t2, up), t3 = coupler(t2, t4);
    return std::vector<Pose>{{a / 2 * std::cos(t2), a / 2 * std::sin(t2), t2},
                             {a * std::cos(t2) + b / 2 * std::cos(t3), a * std::sin(t2) + b / 2 * std::sin(t3), t3},
                             {d + c / 2 * std::cos(t4), c / 2 * std::sin(t4), t4}};
  };
  expect_torque(m, run, poses, {"crank", "coupler", "rocker"});
}

// Newton's second law for the four-bar's coupler and rocker: the reactions
// of their pins (the tree joints', from Simbody's mobilizer reactions), the
// loop's at the coupler's tip (from the loop's multipliers) and their
// weights sum to mass times the centre of mass's acceleration. Simbody
// solves for the multipliers to rounding: 1e-9 of m a is far above it.
TEST(PlanarMechanism, LoopReactionClosesNewtonsLawOnTheFourBarsLinks) {
  const PlanarMechanism m(bundled("four_bar"));
  const PlanarRun run = run_turns(m, 0.37, 3);
  const SimTK::State& s = run.final_state;
  const Eigen::Index last = run.t.size() - 1;
  const SimTK::Vec2 loop = m.loop_reaction(s, 0);  // the rocker's on the coupler's tip
  EXPECT_EQ(loop[0], run.loop_reaction_x(last, 0));
  EXPECT_EQ(loop[1], run.loop_reaction_y(last, 0));
  struct Link {
    const char *name, *joint;
    double sign;  // of the loop's reaction on the link
  };
  for (const Link& l : {Link{"coupler", "crank_coupler", 1}, Link{"rocker", "rocker_pivot", -1}}) {
    const model::PlanarLink& link = *m.spec().find_link(l.name);
    const SimTK::Vec3 a = m.body(l.name).findStationAccelerationInGround(s, SimTK::Vec3(link.com_x, link.com_y, 0));
    const SimTK::Vec2 pin = m.joint_reaction(s, joint_index(m.spec(), l.joint));
    const SimTK::Vec2 sum = pin + l.sign * loop + SimTK::Vec2(0, -9.81 * link.mass);
    const double ma = link.mass * a.norm();
    ASSERT_GT(ma, 1) << l.name;  // N: the check is not vacuous
    EXPECT_NEAR(sum[0], link.mass * a[0], 1e-9 * ma) << l.name;
    EXPECT_NEAR(sum[1], link.mass * a[1], 1e-9 * ma) << l.name;
  }
}

// The arm's forearm on a pivot carried round at w: its absolute angle phi
// obeys J phi'' = m c l1 w^2 sin(w t - phi) - m g c cos(phi) (about the
// moving pivot), integrated here by RK4 at a fine fixed step.
TEST(PlanarMechanism, TwoLinkArmElbowMatchesTheDrivenPendulum) {
  const PlanarMechanism m(bundled("two_link_arm"));
  const double l1 = 0.5, c1 = 0.25, m1 = 2, c2 = 0.2, m2 = 1, I2 = m2 * 0.4 * 0.4 / 12, g = 9.81, w = 2;
  const double J = I2 + m2 * c2 * c2;
  auto accel = [=](double t, double phi) {
    return (m2 * c2 * l1 * w * w * std::sin(w * t - phi) - m2 * g * c2 * std::cos(phi)) / J;
  };
  const PlanarRun run = run_turns(m, 1, 40);
  EXPECT_EQ(m.degrees_of_freedom(), 1);
  const size_t elbow = joint_index(m.spec(), "elbow");
  // At rest relative to the upper arm at t = 0: the forearm turns with it.
  double phi = 0, dphi = w, t = 0, worst_angle = 0, worst_torque = 0;
  const int per_sample = 2000;
  for (Eigen::Index i = 1; i < run.t.size(); ++i) {
    const double h = (run.t(i) - run.t(i - 1)) / per_sample;
    for (int k = 0; k < per_sample; ++k) {
      const double k1 = accel(t, phi), v1 = dphi;
      const double k2 = accel(t + h / 2, phi + h / 2 * v1), v2 = dphi + h / 2 * k1;
      const double k3 = accel(t + h / 2, phi + h / 2 * v2), v3 = dphi + h / 2 * k2;
      const double k4 = accel(t + h, phi + h * v3), v4 = dphi + h * k3;
      phi += h / 6 * (v1 + 2 * v2 + 2 * v3 + v4);
      dphi += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      t += h;
    }
    const double q = w * run.t(i) + run.q(i, static_cast<Eigen::Index>(elbow));
    worst_angle = std::max(worst_angle, std::abs(angle_diff(q, phi)));
    // The shoulder torque: the rate of the angular momentum about O less
    // gravity's moment (the upper arm turns steadily: no contribution but
    // its weight's).
    const double ddphi = accel(t, phi);
    const double px = l1 * std::cos(w * t), py = l1 * std::sin(w * t);
    const double rx = px + c2 * std::cos(phi), ry = py + c2 * std::sin(phi);
    const double ax = -w * w * px + c2 * (-ddphi * std::sin(phi) - dphi * dphi * std::cos(phi));
    const double ay = -w * w * py + c2 * (ddphi * std::cos(phi) - dphi * dphi * std::sin(phi));
    const double tau = I2 * ddphi + m2 * (rx * ay - ry * ax) + g * (m1 * c1 * std::cos(w * t) + m2 * rx);
    worst_torque = std::max(worst_torque, std::abs(run.drive_force(i) - tau));
  }
  EXPECT_LT(worst_angle, 1e-7);
  EXPECT_LT(worst_torque, 1e-7 * (run.drive_force.maxCoeff() - run.drive_force.minCoeff()));
}

// The coupler cut in two halves welded together, the second half's frame
// turned by 0.3 rad: the same mechanism as the bundled four-bar, so the
// same rocker angle and drive torque to the integrator's accuracy.
TEST(PlanarMechanism, WeldedHalvesActAsOneLink) {
  std::ifstream file(std::string(FLEXCRANK_MODELS_DIR) + "/four_bar.urdf");
  std::string xml((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const double yaw = 0.3, half = 0.175, m = 0.6, izz = m * half * half / 12;
  auto turned = [yaw](double x) {  // (x, 0) of the first half in the turned frame
    std::ostringstream os;
    os.precision(17);
    os << std::cos(yaw) * x << " " << -std::sin(yaw) * x;
    return os.str();
  };
  std::ostringstream halves;
  halves.precision(17);
  halves << "<link name='coupler'><inertial><origin xyz='" << half / 2 << " 0 0'/><mass value='" << m << "'/>"
         << "<inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='" << izz << "'/></inertial></link>"
         << "<link name='coupler_b'><inertial><origin xyz='" << turned(half / 2) << " 0'/><mass value='" << m << "'/>"
         << "<inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='" << izz << "'/></inertial></link>"
         << "<joint name='weld' type='fixed'><parent link='coupler'/><child link='coupler_b'/>"
         << "<origin xyz='" << half << " 0 0' rpy='0 0 " << yaw << "'/></joint>";
  const size_t from = xml.find("<link name=\"coupler\">"), to = xml.find("</link>", from) + 7;
  xml.replace(from, to - from, halves.str());
  const std::string loop = "link2=\"coupler\" point2=\"0.35 0\"";
  xml.replace(xml.find(loop), loop.size(), "link2=\"coupler_b\" point2=\"" + turned(half) + "\"");
  const PlanarMechanism one(bundled("four_bar")), two(model::parse_planar_mechanism(xml, "halves.urdf"));
  const PlanarRun a = run_turns(one, 1, 36), b = run_turns(two, 1, 36);
  const Eigen::Index rocker = static_cast<Eigen::Index>(joint_index(one.spec(), "rocker_pivot"));
  const Eigen::Index rocker_b = static_cast<Eigen::Index>(joint_index(two.spec(), "rocker_pivot"));
  EXPECT_LT((a.q.col(rocker) - b.q.col(rocker_b)).cwiseAbs().maxCoeff(), kKinematicTolerance);
  EXPECT_LT((a.drive_force - b.drive_force).cwiseAbs().maxCoeff(),
            kTorqueTolerance * (a.drive_force.maxCoeff() - a.drive_force.minCoeff()));
}

// A pin about -z is a pin about +z counted the other way: a pendulum
// released horizontally under gravity falls clockwise, through negative
// angles about +z and the opposite ones about -z.
TEST(PlanarMechanism, PinAboutMinusZTurnsTheOtherWay) {
  auto pendulum = [](const char* axis, const char* gravity) {
    return std::string("<robot name='p'><link name='world'/><gravity direction='") + gravity +
           "'/><link name='bob'><inertial><origin xyz='1 0 0'/><mass value='1'/>"
           "<inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0.01'/></inertial></link>"
           "<joint name='pivot' type='continuous'><parent link='world'/><child link='bob'/><axis xyz='" +
           axis + "'/></joint></robot>";
  };
  const PlanarMechanism plus(model::parse_planar_mechanism(pendulum("0 0 1", "0 -1 0"), "plus.urdf"));
  const PlanarMechanism minus(model::parse_planar_mechanism(pendulum("0 0 -1", "0 -1 0"), "minus.urdf"));
  PlanarRunOptions o;
  o.t_end = 2;
  o.samples = 20;
  const PlanarRun a = run_planar_mechanism(plus, o), b = run_planar_mechanism(minus, o);
  EXPECT_LT(a.q.col(0).minCoeff(), -1);  // clockwise about +z
  // Two runs, each within ~100 times RK-Merson's accuracy of the motion.
  EXPECT_LT((a.q.col(0) + b.q.col(0)).cwiseAbs().maxCoeff(), kKinematicTolerance);
}

// The assembled state's refusals, each naming what it refuses.
void expect_refused(const std::string& xml, const std::string& message) {
  try {
    const PlanarMechanism m(model::parse_planar_mechanism(xml, "t.urdf"));
    (void)m.assembled_state();
    ADD_FAILURE() << "assembled: " << message;
  } catch (const model::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

TEST(PlanarMechanism, RedundantLoopsAndALockedDriveAreRefused) {
  std::string twice = four_bar_xml(0.1, 0.35, 0.3, 0.4);
  const std::string loop = twice.substr(twice.find("<loop_joint"), twice.find("</robot>") - twice.find("<loop_joint"));
  std::string again = loop;
  again.replace(again.find("'close'"), 7, "'again'");
  twice.replace(twice.find("</robot>"), 8, again + "</robot>");
  expect_refused(twice, "t.urdf: loop_joint 'again': 2 of its closure equations repeat what the tree and the loops");
  // The crank's tip held on the line through it along the crank: the crank
  // cannot turn.
  const std::string locked =
      "<robot name='l'><link name='world'/><link name='crank'><inertial><mass value='1'/>"
      "<inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='1'/></inertial></link>"
      "<joint name='drive' type='continuous'><parent link='world'/><child link='crank'/><axis xyz='0 0 1'/>"
      "<drive speed='1'/></joint><loop_joint name='hold' type='slider' link1='world' point1='0.1 0' axis='1 0' "
      "link2='crank' point2='0.1 0'/></robot>";
  expect_refused(locked, "t.urdf: joint 'drive': the loops lock the driven joint");
}

// Runs m and expects the rank watch to stop it, reporting a lost degree of
// freedom at a time within tolerance of t.
void expect_lost_dof_near(const PlanarMechanism& m, const PlanarRunOptions& o, double t, double tolerance) {
  try {
    (void)run_planar_mechanism(m, o);
    ADD_FAILURE() << "ran through the position where a degree of freedom is lost";
  } catch (const PlanarRunFailure& failure) {
    const std::string what = failure.what();
    EXPECT_EQ(failure.kind, PlanarRunFailure::Kind::lost_freedom) << what;
    const size_t at = what.find("loses a degree of freedom at t = ");
    ASSERT_NE(at, std::string::npos) << what;
    EXPECT_NEAR(std::stod(what.substr(what.find("t = ", at) + 4)), t, tolerance) << what;
    EXPECT_NEAR(failure.t, t, tolerance) << what;
  }
}

// The offset slider-crank driven by its piston towards the crank at 1 m/s:
// the toggle at the inner dead centre, where the rod and crank line up at
// x_B = sqrt((l - r)^2 - e^2), is a lost degree of freedom at the time the
// piston gets there.
TEST(PlanarMechanism, PistonDrivenSliderCrankFailsAtItsDeadCentre) {
  std::ifstream file(std::string(FLEXCRANK_MODELS_DIR) + "/offset_slider_crank.urdf");
  std::string xml((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const std::string crank_drive = "<drive speed=\"50\"/>", guide = "<axis xyz=\"1 0 0\"/>\n    <limit";
  xml.erase(xml.find(crank_drive), crank_drive.size());
  ASSERT_NE(xml.find(guide), std::string::npos);
  xml.insert(xml.find(guide), "<drive speed=\"-1\"/>");
  const PlanarMechanism m(model::parse_planar_mechanism(xml, "piston.urdf"));
  const double r = 0.05, l = 0.2, e = 0.02;
  const double t_dead = (r + std::sqrt(l * l - e * e) - std::sqrt((l - r) * (l - r) - e * e));  // at 1 m/s
  PlanarRunOptions o;
  o.t_end = 0.2;
  o.samples = 20;
  // The watch stops on the step that fails next to it: the crank's speed
  // grows like 1 / sqrt of the distance, so steps shrink to ~1e-5 s there.
  expect_lost_dof_near(m, o, t_dead, 1e-4);
}

TEST(PlanarMechanism, LoopThatCannotCloseIsRefusedNamingIt) {
  // The coupler's pin at 2 b = 0.7 m: longer than the rocker (0.3) and the
  // crank pin's distance to the rocker's pivot (0.3) together.
  const PlanarMechanism m(model::parse_planar_mechanism(four_bar_xml(0.1, 0.35, 0.3, 0.4, 2), "bad.urdf"));
  try {
    (void)m.assembled_state();
    FAIL() << "assembled";
  } catch (const model::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.urdf: loop_joint 'close': the mechanism cannot be assembled"),
              std::string::npos)
        << e.what();
  }
}

TEST(PlanarMechanism, ChangePointFourBarFailsAtItsFlatPosition) {
  // a + d = b + c: at crank angle pi all four links lie on the ground line.
  const double a = 0.1, b = 0.25, c = 0.2, d = 0.35;
  ASSERT_DOUBLE_EQ(a + d, b + c);
  const PlanarMechanism m(model::parse_planar_mechanism(four_bar_xml(a, b, c, d), "change_point.urdf"));
  PlanarRunOptions o;
  o.t_end = 2 * M_PI / 10;
  o.samples = 36;
  // The flat position is at t = pi / 10 s; the watch stops within a step of it.
  expect_lost_dof_near(m, o, M_PI / 10, 0.01);
}

TEST(PlanarMechanism, MasslessLinkWithNothingToMoveIsRefused) {
  std::string xml = four_bar_xml(0.1, 0.35, 0.3, 0.4);
  const std::string rocker = "<link name='rocker'>";
  const size_t at = xml.find(rocker), end = xml.find("</link>", at);
  xml.replace(at, end + 7 - at, "<link name='rocker'/>");
  const PlanarMechanism m(model::parse_planar_mechanism(xml, "massless.urdf"));
  try {
    (void)m.assembled_state();
    FAIL() << "assembled";
  } catch (const model::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'rocker': nothing with mass moves with it"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace flexcrank::simbody
