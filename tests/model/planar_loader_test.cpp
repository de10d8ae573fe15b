// The model file of any planar mechanism: the bundled four-bar's values,
// and a table of bad inputs, each refused with its one-line message.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "flexcrank/model/mechanism_spec.h"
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

struct Bad {
  const char* from;
  const char* to;
  const char* message;  // a part of the one-line error
};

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
      {"<link name=\"block\">", "<link name=\"block\"><flexible/>", "flexible links are not read by 'mechanism' yet"},
      {"EXTRA", "<piston_load/>", "loads are not read by 'mechanism' yet"},
      {"<link name=\"block\">", "<link name=\"block\"><colour/>", "<colour>: unknown element inside <link>"},
      {"link1=\"block\"", "link1=\"nowhere\"", "link1: no link named 'nowhere'"},
      {"link1=\"block\"", "link1=\"arm\"", "link1 and link2 are the same link 'arm'"},
      {"type=\"pin\"", "type=\"ball\"", "<loop_joint>: type: expected pin or slider, got 'ball'"},
      {"type=\"pin\"", "type=\"slider_end\"", "type slider_end closes a flexible rod"},
      {"point2=\"1 0 0\"", "point2=\"1 0 2\"", "point2: expected 'x y' or 'x y 0'"},
      {"type=\"pin\"", "type=\"slider\"", "<loop_joint>: missing required attribute axis"},
      {"point1=\"0 0\"", "point1=\"0 0\" axis=\"1 0\"", "axis: only a slider loop has an axis"},
      {"DRIVE", "<drive speed=\"0\"/>", "speed: expected a nonzero speed"},
      {"DRIVE", "<drive speed=\"3\" stall_torque=\"1\"/>", "unknown attribute"},
      {"<limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"0\"/></joint>",
       "<limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"0\"/><drive speed=\"1\"/></joint>",
       "at most one drive per mechanism"},
      {"type=\"continuous\"><parent link=\"world\"/>",
       "type=\"revolute\"><limit lower=\"-1\" upper=\"1\" effort=\"0\" velocity=\"0\"/><parent link=\"world\"/>",
       "joint 'pivot' is a revolute joint with a range of 2 rad: a driven crank turns fully"},
      {"velocity=\"0\"", "velocity=\"0\"/><dynamics damping=\"0.1\"", "joint 'guide' <dynamics>: damping and friction"},
      {"direction=\"1 -1 0\"", "direction=\"0 0 -1\"", "direction: expected three numbers with z = 0"},
      {"<mass value=\"2\"/>", "<mass value=\"-2\"/>", "link 'block' <inertial> mass: expected [0, 1e15] kg, got -2"},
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
