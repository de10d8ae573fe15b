// The model file of any planar mechanism: the bundled four-bar's values,
// and a table of bad inputs, each refused with its one-line message.
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"

namespace flexcrank::model {
namespace {

TEST(PlanarLoader, BundledFourBarHasItsFileValues) {
  const PlanarMechanismSpec s = load_planar_mechanism(std::string(FLEXCRANK_MODELS_DIR) + "/four_bar.urdf");
  EXPECT_EQ(s.name, "four_bar");
  EXPECT_EQ(s.root, "ground");
  ASSERT_EQ(s.links.size(), 4u);
  ASSERT_EQ(s.joints.size(), 3u);
  // Parents before children: the coupler's joint after the crank's.
  size_t crank = 9, coupler = 9;
  for (size_t k = 0; k < s.joints.size(); ++k) {
    if (s.joints[k].name == "crank_drive") crank = k;
    if (s.joints[k].name == "crank_coupler") coupler = k;
  }
  EXPECT_LT(crank, coupler);
  const PlanarJoint& rocker = *s.find_joint("rocker_pivot");
  EXPECT_EQ(rocker.kind, PlanarJointKind::pin);
  EXPECT_EQ(rocker.x, 0.4);
  EXPECT_NEAR(rocker.yaw, 1.8959394827657876, 1e-15);
  EXPECT_TRUE(rocker.has_range);
  EXPECT_EQ(rocker.lower, -1.5);
  const PlanarLink& c = *s.find_link("coupler");
  EXPECT_EQ(c.mass, 1.2);
  EXPECT_EQ(c.com_x, 0.175);
  EXPECT_EQ(c.izz, 0.01225);
  EXPECT_FALSE(c.massless);
  EXPECT_TRUE(s.find_link("ground")->massless);
  ASSERT_EQ(s.loops.size(), 1u);
  EXPECT_EQ(s.loops[0].kind, PlanarLoopKind::pin);
  EXPECT_EQ(s.loops[0].link1, "rocker");
  EXPECT_EQ(s.loops[0].x2, 0.35);
  EXPECT_TRUE(s.driven);
  EXPECT_EQ(s.drive.joint, "crank_drive");
  EXPECT_EQ(s.drive.speed, 20);
  EXPECT_TRUE(s.gravity);
  EXPECT_EQ(s.gy, -1);  // the default direction
  EXPECT_EQ(s.size, 0.4);
}

// A pendulum with a slider loop: every kind of element once.
const char* kBase = R"(<robot name="t">
  <link name="world"/>
  <gravity g="9.81" direction="1 -1 0"/>
  <link name="arm"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0.1"/></inertial></link>
  <joint name="pivot" type="continuous"><parent link="world"/><child link="arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>DRIVE</joint>
  <link name="block"><inertial><mass value="2"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="guide" type="prismatic"><parent link="world"/><child link="block"/>
    <origin xyz="1 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="0" velocity="0"/></joint>
  <loop_joint name="pin" type="pin" link1="block" point1="0 0" link2="arm" point2="1 0 0"/>
  EXTRA
</robot>)";

std::string model_text(const std::string& from, const std::string& to) {
  std::string s = kBase;
  if (!from.empty()) {
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
  }
  if (s.find("DRIVE") != std::string::npos) s.replace(s.find("DRIVE"), 5, "<drive speed=\"3\"/>");
  if (s.find("EXTRA") != std::string::npos) s.replace(s.find("EXTRA"), 5, "");
  return s;
}

TEST(PlanarLoader, BaseModelLoads) {
  const PlanarMechanismSpec s = parse_planar_mechanism(model_text("", ""), "t.urdf");
  EXPECT_EQ(s.joints.size(), 2u);
  EXPECT_EQ(s.find_joint("guide")->kind, PlanarJointKind::slider);
  EXPECT_EQ(s.find_joint("guide")->axis_y, 1);
  EXPECT_NEAR(s.gx, std::sqrt(0.5), 1e-15);
  EXPECT_EQ(s.loops[0].x2, 1);
}

// Friction on the base model's guide, whose block carries the rigid arm by
// the pin loop: accepted, its normal force the guide's reaction (the arm's
// accelerations act across the guide), and said why.
TEST(PlanarLoader, GuideCarryingARigidLinkRubsByItsReaction) {
  const PlanarMechanismSpec s = parse_planar_mechanism(
      model_text("velocity=\"0\"/></joint>",
                 "velocity=\"0\"/><dynamics friction=\"0\" friction_coefficient=\"0.1\"/></joint>"),
      "t.urdf");
  const auto index = [&](const char* name) { return s.joint_index(name); };
  EXPECT_THROW(index("no_such_joint"), std::out_of_range);
  std::string why;
  const GuideGroup g = guide_group(s, index("guide"), why);
  EXPECT_EQ(why, "");
  EXPECT_TRUE(g.by_reaction);
  EXPECT_TRUE(g.beam_ends.empty());
  EXPECT_EQ(g.why_reaction, "loop_joint 'pin' joins rigid link 'arm' to link 'block' on the guide");
  EXPECT_FALSE(guide_group(s, index("pivot"), why).by_reaction);
  EXPECT_EQ(why, "joint 'pivot' is not a slider");
}

// Elements and attributes that cannot act on planar motion: accepted, and
// the mechanism read is the same.
TEST(PlanarLoader, ElementsWithoutEffectChangeNothing) {
  const PlanarMechanismSpec plain = parse_planar_mechanism(model_text("", ""), "t.urdf");
  std::string text = model_text("<origin xyz=\"0.5 0 0\"/>", "<origin xyz=\"0.5 0 0\" rpy=\"0 0 0.7\"/>");
  const std::string drawing =
      "<visual><geometry><box size=\"1 0.1 0.1\"/></geometry><material name=\"red\"/></visual>"
      "<collision><geometry><cylinder radius=\"0.1\" length=\"1\"/></geometry></collision>";
  auto replace = [&text](const std::string& from, const std::string& to) {
    ASSERT_NE(text.find(from), std::string::npos) << from;
    text.replace(text.find(from), from.size(), to);
  };
  replace("</inertial></link>", "</inertial>" + drawing + "</link>");
  replace("ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\"", "ixx=\"3\" ixy=\"0.1\" ixz=\"0.2\" iyy=\"4\"");
  replace("<axis xyz=\"0 1 0\"/>",
          "<axis xyz=\"0 1 0\"/><calibration rising=\"0.1\"/><safety_controller k_velocity=\"1\"/>");
  replace("</robot>",
          "<material name=\"blue\"><color rgba=\"0 0 1 1\"/></material><transmission name=\"x\"/>"
          "<gazebo reference=\"arm\"/></robot>");
  const PlanarMechanismSpec s = parse_planar_mechanism(text, "t.urdf");
  ASSERT_EQ(s.links.size(), plain.links.size());
  for (size_t i = 0; i < s.links.size(); ++i) {
    EXPECT_EQ(s.links[i].mass, plain.links[i].mass);
    EXPECT_EQ(s.links[i].izz, plain.links[i].izz);
    EXPECT_EQ(s.links[i].com_x, plain.links[i].com_x);
    EXPECT_EQ(s.links[i].com_y, plain.links[i].com_y);
  }
  ASSERT_EQ(s.joints.size(), plain.joints.size());
  for (size_t i = 0; i < s.joints.size(); ++i) {
    EXPECT_EQ(s.joints[i].x, plain.joints[i].x);
    EXPECT_EQ(s.joints[i].yaw, plain.joints[i].yaw);
    EXPECT_EQ(s.joints[i].axis_y, plain.joints[i].axis_y);
  }
  EXPECT_EQ(s.size, plain.size);
}

// A motor, joint damping and friction and effort tables by angle and by
// time: read with their units (degrees to radians), and the tables
// periodic and linear in between, wrapping from the last point to the first.
TEST(PlanarLoader, DrivesAndLoadsAreRead) {
  std::string text = model_text("DRIVE",
                                "<drive stall_torque=\"4\" free_speed=\"8\" speed=\"2\"/>"
                                "<dynamics damping=\"0.5\" friction=\"0.25\" friction_speed=\"0.01\"/>"
                                "<effort_table by=\"time\" period=\"2\" time=\"0 1\" effort=\"1 3\"/>");
  const std::string guide_limit = "velocity=\"0\"/>";
  ASSERT_NE(text.find(guide_limit), std::string::npos);
  text.insert(text.find(guide_limit) + guide_limit.size(),
              "<effort_table by=\"angle\" angle_deg=\"90 270\" effort=\"-1 1\"/><dynamics damping=\"3\"/>");
  const PlanarMechanismSpec s = parse_planar_mechanism(text, "t.urdf");
  EXPECT_EQ(s.drive.kind, PlanarDriveKind::motor);
  EXPECT_EQ(s.drive.stall_effort, 4);
  EXPECT_EQ(s.drive.free_speed, 8);
  EXPECT_EQ(s.drive.speed, 2);
  const PlanarJoint& pivot = *s.find_joint("pivot");
  EXPECT_EQ(pivot.damping, 0.5);
  EXPECT_EQ(pivot.friction, 0.25);
  EXPECT_EQ(pivot.friction_speed, 0.01);
  EXPECT_EQ(s.find_joint("guide")->damping, 3);
  EXPECT_EQ(s.find_joint("guide")->friction_speed, 1e-3);  // the default
  ASSERT_EQ(s.efforts.size(), 2u);
  const PlanarEffortTable& time = s.efforts[0].joint == "pivot" ? s.efforts[0] : s.efforts[1];
  const PlanarEffortTable& angle = s.efforts[0].joint == "pivot" ? s.efforts[1] : s.efforts[0];
  EXPECT_EQ(time.by, EffortIndex::time);
  EXPECT_EQ(time.period, 2);
  EXPECT_DOUBLE_EQ(time.value(0.5), 2);
  EXPECT_DOUBLE_EQ(time.value(1.5), 2);   // back from 3 to 1 over [1, 2)
  EXPECT_DOUBLE_EQ(time.value(-0.5), 2);  // periodic
  EXPECT_DOUBLE_EQ(time.value(4.25), 1.5);
  EXPECT_EQ(angle.by, EffortIndex::angle);
  EXPECT_DOUBLE_EQ(angle.at[0], M_PI / 2);
  EXPECT_DOUBLE_EQ(angle.value(M_PI), 0);
  EXPECT_DOUBLE_EQ(angle.value(0), 0);  // the wrap segment from 270 to 450 degrees
  EXPECT_DOUBLE_EQ(angle.value(2 * M_PI + M_PI / 2), -1);
}

// A flexible link: its beam's values, its mass and inertia those of a
// uniform rod, its children at either end.
TEST(PlanarLoader, FlexibleLinkIsRead) {
  const std::string text =
      model_text("EXTRA",
                 "<link name='rod'><flexible length='0.5' elements='3' youngs_modulus='1e9' density='1000' area='1e-4' "
                 "second_moment='1e-9' rayleigh_beta='1e-4' element='2-node'/></link><joint name='r' type='continuous'>"
                 "<parent link='arm'/><child link='rod'/><axis xyz='0 0 1'/></joint><link name='tip'/><joint name='t' "
                 "type='fixed'><parent link='rod'/><child link='tip'/><origin xyz='0.5 0 0'/></joint>");
  const PlanarMechanismSpec s = parse_planar_mechanism(text, "t.urdf");
  const PlanarLink& rod = *s.find_link("rod");
  EXPECT_TRUE(rod.flexible);
  EXPECT_FALSE(rod.massless);
  EXPECT_EQ(rod.beam.elements, 3);
  EXPECT_TRUE(rod.beam.two_node);
  EXPECT_EQ(rod.beam.rayleigh_beta, 1e-4);
  EXPECT_DOUBLE_EQ(rod.mass, 1000 * 1e-4 * 0.5);
  EXPECT_DOUBLE_EQ(rod.com_x, 0.25);
  EXPECT_DOUBLE_EQ(rod.izz, rod.mass * 0.25 / 12);
}

// A slider-crank file (the seed's format) is read as its planar mechanism
// (planar_slider_crank): the bundled compressor's motor and flywheel, rod,
// piston, gas table and friction, and the seed's slider loop without a
// piston mass.
TEST(PlanarLoader, SliderCrankFileIsReadAsItsPlanarMechanism) {
  const PlanarMechanismSpec c =
      load_planar_mechanism(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997_compressor.urdf");
  EXPECT_EQ(c.name, "fung_chen_1997_compressor");
  ASSERT_EQ(c.links.size(), 4u);
  const PlanarLink& crank = *c.find_link("crank");
  EXPECT_EQ(crank.izz, 0.02);  // the flywheel
  EXPECT_DOUBLE_EQ(crank.mass, 2 * 0.02 / (0.0508 * 0.0508));
  EXPECT_EQ(crank.com_x, 0);
  ASSERT_TRUE(c.driven);
  EXPECT_EQ(c.drive.kind, PlanarDriveKind::motor);
  EXPECT_EQ(c.drive.joint, "crank_drive");
  EXPECT_EQ(c.drive.speed, 100);
  EXPECT_EQ(c.drive.stall_effort, 20);
  EXPECT_EQ(c.drive.free_speed, 110);
  const PlanarLink& rod = *c.find_link("rod");
  ASSERT_TRUE(rod.flexible);
  EXPECT_EQ(rod.beam.length, 0.254);
  EXPECT_EQ(rod.beam.elements, 4);
  EXPECT_EQ(rod.beam.E, 2.0684e11);
  EXPECT_EQ(rod.beam.I, 1.35492e-10);
  EXPECT_EQ(rod.beam.rayleigh_beta, 0.002);
  EXPECT_FALSE(rod.beam.two_node);
  EXPECT_EQ(c.find_joint("crank_pin")->x, 0.0508);
  const PlanarJoint& guide = *c.find_joint("slider_guide");
  EXPECT_EQ(guide.kind, PlanarJointKind::slider);
  EXPECT_DOUBLE_EQ(guide.x, 0.0508 + 0.254);
  EXPECT_EQ(guide.friction_coefficient, 0.05);
  EXPECT_EQ(guide.friction_speed, 0.01);
  EXPECT_EQ(c.find_link("slider")->mass, 0.5);
  ASSERT_EQ(c.efforts.size(), 1u);
  EXPECT_EQ(c.efforts[0].joint, "slider_guide");
  EXPECT_EQ(c.efforts[0].by, EffortIndex::angle);
  EXPECT_EQ(c.efforts[0].effort, (std::vector<double>{-600, -100, 0, 0, -100, -400}));
  EXPECT_DOUBLE_EQ(c.efforts[0].at[1], M_PI / 6);
  ASSERT_EQ(c.loops.size(), 1u);
  EXPECT_EQ(c.loops[0].kind, PlanarLoopKind::pin);
  EXPECT_EQ(c.loops[0].link1, "slider");
  EXPECT_EQ(c.loops[0].link2, "rod");
  EXPECT_EQ(c.loops[0].x2, 0.254);
  EXPECT_TRUE(c.gravity);
  EXPECT_EQ(c.g, 9.80665);
  EXPECT_TRUE(c.ignored.empty());
  EXPECT_EQ(c.find_link("rod")->beam.rayleigh_alpha, 0.002);  // the file's, as the beam's mass-proportional damping
  EXPECT_EQ(c.find_link("rod")->beam.rayleigh_beta, 0.002);
  const PlanarMechanismSpec seed = load_planar_mechanism(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
  EXPECT_EQ(seed.drive.kind, PlanarDriveKind::speed);
  EXPECT_TRUE(seed.find_link("crank")->massless);
  EXPECT_EQ(seed.find_joint("slider_guide"), nullptr);
  ASSERT_EQ(seed.loops.size(), 1u);
  EXPECT_EQ(seed.loops[0].kind, PlanarLoopKind::slider);
  EXPECT_EQ(seed.loops[0].link1, "world");
  EXPECT_EQ(seed.loops[0].axis_x, 1);
  EXPECT_FALSE(seed.gravity);
}

// What the planar mechanism cannot take from a slider-crank file: the
// pinned end, and a piston load on a massless slider.
TEST(PlanarLoader, SliderCrankFileRefusesWhatItCannotModel) {
  MechanismSpec s = load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
  s.bc = fe::BoundaryCondition::pinned;
  EXPECT_THROW(
      {
        try {
          planar_slider_crank(s, "seed");
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("the slider end only (got boundary pinned)"), std::string::npos);
          throw;
        }
      },
      InputError);
  s.bc = fe::BoundaryCondition::slider;
  s.piston.friction = 0.1;
  EXPECT_THROW(planar_slider_crank(s, "seed"), InputError);
}

struct Bad {
  std::string from;
  std::string to;
  std::string message;  // a part of the one-line error
};

// A flexible link's beam, 0.5 m long.
const char* kBeam =
    "<flexible length=\"0.5\" youngs_modulus=\"1e9\" density=\"1000\" area=\"1e-4\" second_moment=\"1e-9\"/>";

TEST(PlanarLoader, BadInputsAreRefusedWithOneLine) {
  const std::vector<Bad> cases = {
      {"<axis xyz=\"0 0 1\"/>", "<axis xyz=\"1 0 0\"/>",
       "joint 'pivot' axis: a pin turns about the plane's normal, expected (0 0 1) or (0 0 -1), got (1 0 0)"},
      {"<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 1 1\"/>", "joint 'guide' axis: a slider moves in the plane"},
      {"<origin xyz=\"1 0 0\"/>", "<origin xyz=\"1 0 0.1\"/>", "joint 'guide' origin xyz: z must be 0"},
      {"rpy=\"0 0 0\"", "rpy=\"0.1 0 0\"", "joint 'pivot' origin rpy: roll and pitch must be 0"},
      {"<origin xyz=\"0.5 0 0\"/>", "<origin xyz=\"0.5 0 1\"/>", "link 'arm' <inertial> origin xyz: z must be 0"},
      {"type=\"continuous\"", "type=\"floating\"",
       "joint 'pivot' type: expected revolute, continuous, prismatic or fixed"},
      {"<link name=\"arm\"><inertial>", "<link name=\"arm\"><flexible length=\"1\"/><inertial>",
       "link 'arm' is flexible: its mass is its beam's (density, area), so its <inertial> must be absent or zero"},
      {"EXTRA", "<piston_load/>", "loads are not read by 'mechanism' yet"},
      {"EXTRA",
       std::string("<link name=\"rod\">") + kBeam +
           "</link><joint name=\"r\" type=\"continuous\">"
           "<parent link=\"arm\"/><child link=\"rod\"/><axis xyz=\"0 0 1\"/></joint><link name=\"tip\"/>"
           "<joint name=\"t\" type=\"fixed\"><parent link=\"rod\"/><child link=\"tip\"/>"
           "<origin xyz=\"0.25 0 0\"/></joint>",
       "joint 't' sits at (0.25 0) on flexible link 'rod': a flexible link is joined at its ends, (0 0) or (0.5 0)"},
      {"EXTRA",
       std::string("<link name=\"rod\">") + kBeam +
           "</link><joint name=\"r\" type=\"continuous\">"
           "<parent link=\"arm\"/><child link=\"rod\"/><axis xyz=\"0 0 1\"/></joint><loop_joint name=\"mid\" "
           "type=\"pin\" link1=\"world\" point1=\"2 0\" link2=\"rod\" point2=\"0.3 0\"/>",
       "loop_joint 'mid': point2 is at (0.3 0) on flexible link 'rod': a flexible link is joined at its ends, (0 0) "
       "or (0.5 0)"},
      {"EXTRA",
       "<link name=\"rod\"><flexible length=\"0.5\" youngs_modulus=\"1e9\" density=\"1000\" "
       "area=\"1e-4\" second_moment=\"1e-9\" element=\"5-node\"/></link>"
       "<joint name=\"r\" type=\"continuous\"><parent link=\"arm\"/><child link=\"rod\"/><axis xyz=\"0 0 1\"/></joint>",
       "element: expected 3-node or 2-node, got '5-node'"},
      {"EXTRA",
       "<link name=\"rod\"><flexible length=\"0.5\" youngs_modulus=\"1e9\" density=\"1000\" "
       "area=\"1e-4\" second_moment=\"1e-9\" rayleigh_alpha=\"-1\"/></link>"
       "<joint name=\"r\" type=\"continuous\"><parent link=\"arm\"/><child link=\"rod\"/><axis xyz=\"0 0 1\"/></joint>",
       "rayleigh_alpha"},
      {"EXTRA",
       "<link name=\"rod\"><flexible length=\"0.5\" youngs_modulus=\"1e9\" density=\"1000\" "
       "area=\"1e-4\"/></link>"
       "<joint name=\"r\" type=\"continuous\"><parent link=\"arm\"/><child link=\"rod\"/><axis xyz=\"0 0 1\"/></joint>",
       "missing required attribute second_moment"},
      {"<link name=\"block\">", "<link name=\"block\"><colour/>", "<colour>: unknown element inside <link>"},
      {"link1=\"block\"", "link1=\"nowhere\"", "link1: no link named 'nowhere'"},
      {"link1=\"block\"", "link1=\"arm\"", "link1 and link2 are the same link 'arm'"},
      {"type=\"pin\"", "type=\"ball\"", "<loop_joint>: type: expected pin or slider, got 'ball'"},
      {"type=\"pin\"", "type=\"slider_end\"",
       "t.urdf: a slider-crank file (its loop_joint is type slider_end): missing required element <flexible>"},
      {"point2=\"1 0 0\"", "point2=\"1 0 2\"", "point2: expected 'x y' or 'x y 0'"},
      {"point2=\"1 0 0\"", "point2=\"1e10 0 0\"", "point2: expected coordinates of at most 1e9 m"},
      {"<origin xyz=\"1 0 0\"/>", "<origin xyz=\"2e9 0 0\"/>",
       "joint 'guide' origin xyz: expected finite coordinates of at most 1e9 m, got (2000000000 0 0)"},
      {"type=\"pin\"", "type=\"slider\"", "<loop_joint>: missing required attribute axis"},
      {"point1=\"0 0\"", "point1=\"0 0\" axis=\"1 0\"", "axis: only a slider loop has an axis"},
      {"DRIVE", "<drive speed=\"0\"/>", "speed: expected a nonzero speed"},
      {"DRIVE", "<drive speed=\"3\" stall_torque=\"1\"/>", "<drive>: missing required attribute free_speed"},
      {"DRIVE", "<drive stall_torque=\"0\" free_speed=\"2\"/>", "stall_torque: expected in (0, 1e9]"},
      {"DRIVE", "<drive stall_torque=\"1\" free_speed=\"-2\"/>", "free_speed: expected in (0, 1e6]"},
      {"DRIVE", "<drive speed=\"3\" torque=\"1\"/>", "unknown attribute"},
      {"velocity=\"0\"", "velocity=\"0\"/><dynamics damping=\"-0.1\"",
       "joint 'guide' <dynamics>: damping and friction must be in [0, 1e9], got -0.1 and 0"},
      {"velocity=\"0\"", "velocity=\"0\"/><dynamics friction=\"1\" friction_speed=\"0\"",
       "friction_speed: expected in (0, 1e3], got 0"},
      {"velocity=\"0\"", "velocity=\"0\"/><dynamics friction=\"1\" stiction=\"2\"", "unknown attribute"},
      {"EXTRA",
       "<link name=\"tip\"/><joint name=\"tip\" type=\"fixed\"><parent link=\"arm\"/><child link=\"tip\"/>"
       "<dynamics damping=\"1\"/></joint>",
       "joint 'tip' <dynamics>: a fixed joint does not move"},
      {"velocity=\"0\"", "velocity=\"0\"/><effort_table time=\"0\" effort=\"1\" period=\"1\"",
       "by: expected angle (the driving joint's) or time, got ''"},
      {"velocity=\"0\"", "velocity=\"0\"/><effort_table by=\"time\" time=\"0 0.5\" effort=\"1\" period=\"1\"",
       "time and effort: expected lists of equal, nonzero length, got 2 and 1"},
      {"velocity=\"0\"", "velocity=\"0\"/><effort_table by=\"time\" time=\"0 1\" effort=\"1 2\" period=\"1\"",
       "time: expected ascending values in [0, period), got '0 1'"},
      {"velocity=\"0\"", "velocity=\"0\"/><effort_table by=\"time\" time=\"0\" effort=\"1\"",
       "missing required attribute period"},
      {"velocity=\"0\"", "velocity=\"0\"/><effort_table by=\"angle\" angle_deg=\"90 30\" effort=\"1 2\"",
       "angle_deg: expected ascending values in [0, 360), got '90 30'"},
      {"velocity=\"0\"", "velocity=\"0\"/><effort_table by=\"angle\" angle_deg=\"0\" effort=\"2e9\"",
       "effort: expected values in [-1e9, 1e9], got 2000000000"},
      {"velocity=\"0\"",
       "velocity=\"0\"/><effort_table by=\"angle\" angle_deg=\"0\" effort=\"1\"/>"
       "<effort_table by=\"angle\" angle_deg=\"0\" effort=\"1\"",
       "one effort_table per joint"},
      {"DRIVE", "<effort_table by=\"angle\" angle_deg=\"0\" effort=\"1\"/>",
       "by angle: indexed by the driving joint's angle, but no revolute joint has a <drive>"},
      {"EXTRA",
       "<link name=\"tip\"/><joint name=\"tip\" type=\"fixed\"><parent link=\"arm\"/><child link=\"tip\"/>"
       "<effort_table by=\"time\" period=\"1\" time=\"0\" effort=\"1\"/></joint>",
       "joint 'tip' is fixed: an effort there does nothing"},
      {"<limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"0\"/></joint>",
       "<limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"0\"/><drive speed=\"1\"/></joint>",
       "at most one drive per mechanism"},
      {"type=\"continuous\"><parent link=\"world\"/>",
       "type=\"revolute\"><limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"0\"/><parent link=\"world\"/>",
       "joint 'pivot' is a revolute joint with a range of 2 rad: a driven crank turns fully"},
      {"direction=\"1 -1 0\"", "direction=\"0 0 -1\"", "direction: expected three numbers with z = 0"},
      {"<mass value=\"2\"/>", "<mass value=\"-2\"/>", "link 'block' <inertial> mass: expected [0, 1e15] kg, got -2"},
      {"izz=\"0.1\"", "izz=\"-0.1\"", "link 'arm' <inertial> izz: expected [0, 1e15] kg m^2, got -0.1"},
      {"<mass value=\"1\"/>", "<mass value=\"0\"/>",
       "link 'arm' <inertial>: izz 0.1 with mass 0: a body with inertia needs a mass"},
      {"DRIVE", "<drive speed=\"3\"/><limit effort=\"0\" velocity=\"2\"/>",
       "speed 3 exceeds joint 'pivot' <limit velocity> 2"},
      {"lower=\"-1\" upper=\"1\"", "lower=\"1\" upper=\"-1\"", "joint 'guide' <limit>: expected lower <= upper"},
      {"velocity=\"0\"", "velocity=\"-1\"", "velocity and effort must be >= 0"},
      {"velocity=\"0\"", "velocity=\"0\"/><mimic joint=\"pivot\"", "joint 'guide' <mimic>: coupled joints are not"},
      {"type=\"prismatic\"", "type=\"planar\"", "joint 'guide' type: expected revolute, continuous, prismatic"},
      {"EXTRA",
       "<link name=\"tip\"/><joint name=\"tip\" type=\"fixed\"><parent link=\"arm\"/><child link=\"tip\"/>"
       "<drive speed=\"1\"/></joint>",
       "at most one drive per mechanism"},
      {"DRIVE</joint>",
       "</joint><link name=\"tip\"/><joint name=\"tip\" type=\"fixed\"><parent link=\"arm\"/>"
       "<child link=\"tip\"/><drive speed=\"1\"/></joint>",
       "joint 'tip' is fixed: there is nothing to drive"},
      {"EXTRA", "<loop_joint name=\"pin\" type=\"pin\" link1=\"world\" point1=\"0 0\" link2=\"arm\" point2=\"0 0\"/>",
       "name: a second loop called 'pin'"},
      {"EXTRA", "<loop_joint name=\"pivot\" type=\"pin\" link1=\"world\" point1=\"0 0\" link2=\"arm\" point2=\"0 0\"/>",
       "name: a joint is called 'pivot' too: name the loop apart"},
      {"EXTRA", "<loop_joint type=\"pin\" link1=\"world\" point1=\"0 0\" link2=\"arm\" point2=\"0 0\"/>",
       "missing required attribute name"},
      {"velocity=\"0\"/></joint>", "velocity=\"0\"/><dynamics friction=\"0\" friction_coefficient=\"11\"/></joint>",
       "friction_coefficient: expected in [0, 10], got 11"},
      {"DRIVE</joint>", "DRIVE<dynamics friction=\"0\" friction_coefficient=\"0.1\"/></joint>",
       "joint 'pivot' <dynamics> friction_coefficient: only a slider's guide has a normal force to scale"},
  };
  for (const Bad& c : cases) {
    try {
      (void)parse_planar_mechanism(model_text(c.from, c.to), "t.urdf");
      ADD_FAILURE() << "accepted: " << c.to;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("t.urdf: ", 0), 0u) << what;
      EXPECT_NE(what.find(c.message), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace flexcrank::model
