// The model file loader: the bundled model's values, and a table of bad
// inputs, each refused with its exact one-line message.
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "flexcrank/model/model_loader.h"

namespace flexcrank::model {
namespace {

TEST(ModelLoader, BundledModelHasTheDocumentedValues) {
  const MechanismSpec s = load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
  EXPECT_EQ(s.r, 0.0508);
  EXPECT_EQ(s.L, 0.254);
  EXPECT_EQ(s.Omega, 100.0);
  EXPECT_EQ(s.E, 2.0684e11);
  EXPECT_EQ(s.rho, 7747.96);
  EXPECT_EQ(s.A, 1.6129e-4);
  EXPECT_EQ(s.I, 1.35492e-10);
  EXPECT_EQ(s.kappa, 0.85);
  EXPECT_EQ(s.nu, 0.3);
  EXPECT_EQ(s.slider_mass, 0.0);
  EXPECT_EQ(s.rayleigh_alpha, 0.002);
  EXPECT_EQ(s.rayleigh_beta, 0.002);
  EXPECT_EQ(s.elements, 4);
  EXPECT_FALSE(s.geometric_stiffness);
  EXPECT_TRUE(s.shear_deformation);
  EXPECT_EQ(s.mass, fe::MassModel::consistent);
  EXPECT_EQ(s.bc, fe::BoundaryCondition::slider);
  const MechanismSpec l = load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997_light.urdf");
  EXPECT_EQ(l.rayleigh_alpha, 0.0);
  EXPECT_EQ(l.rayleigh_beta, 1e-7);
  EXPECT_FALSE(s.has_corotational_loads());
  // The compressor: motor, piston load, gravity (flexcrank corotational).
  const MechanismSpec c = load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997_compressor.urdf");
  EXPECT_TRUE(c.has_corotational_loads());
  EXPECT_TRUE(c.motor.torque_driven);
  EXPECT_EQ(c.motor.stall_torque, 20.0);
  EXPECT_EQ(c.motor.free_speed, 110.0);
  EXPECT_EQ(c.motor.flywheel_inertia, 0.02);
  const std::vector<double> degrees = {0, 30, 60, 180, 270, 330};
  ASSERT_EQ(c.piston.gas_theta.size(), degrees.size());
  // The file's degrees in radians (exact: the same product).
  for (size_t i = 0; i < degrees.size(); ++i) EXPECT_EQ(c.piston.gas_theta[i], degrees[i] * M_PI / 180);
  EXPECT_EQ(c.piston.gas_force, (std::vector<double>{600, 100, 0, 0, 100, 400}));
  EXPECT_EQ(c.piston.friction, 0.05);
  EXPECT_EQ(c.piston.friction_speed, 0.01);
  EXPECT_TRUE(c.gravity);
  EXPECT_EQ(c.g, 9.80665);
  EXPECT_EQ(c.slider_mass, 0.5);
}

// A compact model; the line numbers in the expected messages refer to it.
const char* kTemplate = R"(<?xml version="1.0"?>
<robot name="t">
  <link name="world"/>
  <link name="crank"/>
  <joint name="drive_joint" type="continuous">
    <parent link="world"/><child link="crank"/><axis xyz="0 0 1"/>
    <drive speed="100"/>
  </joint>
  <link name="rod">
    <flexible length="0.254" elements="4" youngs_modulus="2.0684e11" density="7747.96" area="1.6129e-4" second_moment="1.35492e-10"/>
  </link>
  <joint name="pin" type="continuous">
    <parent link="crank"/><child link="rod"/><origin xyz="0.0508 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="slider"><inertial><mass value="0.5"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="guide" type="prismatic">
    <parent link="world"/><child link="slider"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="0" velocity="0"/>
  </joint>
  <loop_joint name="b" type="slider_end" link="rod" slider="slider"/>
</robot>
)";

std::string with(const std::string& from, const std::string& to) {
  std::string s = kTemplate;
  const size_t p = s.find(from);
  if (p == std::string::npos)
    ADD_FAILURE() << "template lacks " << from;
  else
    s.replace(p, from.size(), to);
  return s;
}

std::string nested(int depth) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += "<x>";
  for (int i = 0; i < depth; ++i) s += "</x>";
  return s;
}

TEST(ModelLoader, PercentInACommentIsHarmless) {
  // Comments never reach urdfdom's messages, so '%' stays allowed there.
  const MechanismSpec s =
      parse_model(with("<link name=\"world\"/>", "<!-- 5% damping, %n --><link name=\"world\"/>"), "t.urdf");
  EXPECT_EQ(s.elements, 4);
}

TEST(ModelLoader, TemplateLoadsWithDefaults) {
  const MechanismSpec s = parse_model(kTemplate, "t.urdf");
  EXPECT_EQ(s.nu, 0.3);
  EXPECT_EQ(s.kappa, 0.85);
  EXPECT_EQ(s.rayleigh_alpha, 0.0);
  EXPECT_EQ(s.slider_mass, 0.5);
  EXPECT_EQ(s.bc, fe::BoundaryCondition::slider);
}

struct Bad {
  const char* name;
  std::string text;
  std::string message;
};

// Each case refused with its one-line message. "{digits}" in an expected
// message stands for the digits of a computed value: the text before and
// after it must match.
void expect_each_refused(const std::vector<Bad>& cases) {
  for (const Bad& b : cases) {
    try {
      parse_model(b.text, "t.urdf");
      ADD_FAILURE() << b.name << ": accepted";
    } catch (const InputError& e) {
      const std::string what = e.what(), expected = b.message;
      EXPECT_EQ(what.find('\n'), std::string::npos) << b.name;
      const size_t mark = expected.find("{digits}");
      if (mark == std::string::npos) {
        EXPECT_EQ(what, expected) << b.name;
      } else {
        EXPECT_EQ(what.substr(0, mark), expected.substr(0, mark)) << b.name;
        const std::string tail = expected.substr(mark + 8);
        EXPECT_EQ(what.substr(what.size() - std::min(what.size(), tail.size())), tail) << b.name;
      }
    }
  }
}

TEST(ModelLoader, RefusesEachBadInputWithItsMessage) {
  const std::string F = "t.urdf: line 10: <flexible>: ";
  const std::vector<Bad> cases = {
      {"not xml", "this is not xml", "t.urdf: not XML: Error document empty. at line 0"},
      {"unclosed", "<robot><link name='a'></robot>", "t.urdf: not XML: Error reading end tag. at line 1"},
      {"wrong root", "<model/>", "t.urdf: expected a <robot> root element, got <model>"},
      {"doctype", std::string("<!DOCTYPE robot [<!ENTITY x \"y\">]>\n") + kTemplate,
       "t.urdf: DOCTYPE declarations are refused (no DTDs or entities in model files)"},
      {"not utf8", with("name=\"t\"", "name=\"\xff\""), "t.urdf: not valid UTF-8 at byte offset 35"},
      {"missing E", with(" youngs_modulus=\"2.0684e11\"", ""), (F + "missing required attribute youngs_modulus")},
      {"non-numeric", with("density=\"7747.96\"", "density=\"heavy\""),
       (F + "density: expected a number, got 'heavy'")},
      {"trailing text", with("density=\"7747.96\"", "density=\"7747.96kg\""),
       (F + "density: expected a number, got '7747.96kg'")},
      {"nan", with("area=\"1.6129e-4\"", "area=\"nan\""), (F + "area: expected a finite number, got 'nan'")},
      {"inf", with("area=\"1.6129e-4\"", "area=\"inf\""), (F + "area: expected a finite number, got 'inf'")},
      {"negative E", with("youngs_modulus=\"2.0684e11\"", "youngs_modulus=\"-1\""),
       (F + "youngs_modulus: expected a finite number in [1e-12, 1e15], got -1")},
      {"huge", with("density=\"7747.96\"", "density=\"1e308\""),
       (F + "density: expected a finite number in [1e-12, 1e15], got 1e+308")},
      {"tiny", with("second_moment=\"1.35492e-10\"", "second_moment=\"1e-308\""),
       (F + "second_moment: expected a finite number in [1e-12, 1e15], got 1e-308")},
      {"nu", with("elements=\"4\"", "elements=\"4\" poisson_ratio=\"0.5\""),
       (F + "poisson_ratio: expected in [0, 0.5), got 0.5")},
      {"kappa", with("elements=\"4\"", "elements=\"4\" shear_coefficient=\"0\""),
       (F + "shear_coefficient: expected in (0, 1], got 0")},
      {"elements 0", with("elements=\"4\"", "elements=\"0\""), (F + "elements: expected an integer in 1..1000, got 0")},
      {"elements big", with("elements=\"4\"", "elements=\"1001\""),
       (F + "elements: expected an integer in 1..1000, got 1001")},
      {"elements frac", with("elements=\"4\"", "elements=\"2.5\""),
       (F + "elements: expected an integer in 1..1000, got 2.5")},
      {"modes frac", with("elements=\"4\"", "elements=\"4\" modes=\"1.5\""),
       (F + "modes: expected an integer in 0..2999, got 1.5")},
      {"modes above the mesh", with("elements=\"4\"", "elements=\"4\" modes=\"12\""),
       "t.urdf: modes: expected an integer in 0..11 for 4 elements, got 12"},
      {"negative damping", with("elements=\"4\"", "elements=\"4\" rayleigh_beta=\"-0.1\""),
       (F + "rayleigh_beta: expected in [0, 1e3] s, got -0.1")},
      {"unknown mass", with("elements=\"4\"", "elements=\"4\" mass_model=\"diagonal\""),
       (F + "mass_model: expected consistent or lumped, got 'diagonal'")},
      {"bad bool", with("elements=\"4\"", "elements=\"4\" geometric_stiffness=\"yes\""),
       (F + "geometric_stiffness: expected true or false, got 'yes'")},
      {"bad shear bool", with("elements=\"4\"", "elements=\"4\" shear_deformation=\"off\""),
       (F + "shear_deformation: expected true or false, got 'off'")},
      {"unknown attribute", with("elements=\"4\"", "elements=\"4\" colour=\"red\""),
       (F + "unknown attribute 'colour' (expected one of area, density, elements, geometric_stiffness, length, "
            "mass_model, modes, poisson_ratio, quasi_static_above, rayleigh_alpha, rayleigh_beta, second_moment, "
            "shear_coefficient, shear_deformation, strain_limit, youngs_modulus)")},
      {"duplicate flexible",
       with("</link>\n  <joint name=\"pin\"", "<flexible length=\"1\"/></link>\n  <joint name=\"pin\""),
       "t.urdf: line 11: <flexible>: duplicated element <flexible> (first at line 10)"},
      {"crank too long", with("xyz=\"0.0508 0 0\"", "xyz=\"0.3 0 0\""),
       "t.urdf: crank/rod ratio: expected lambda = r / L in (0, 0.95], got 1.1811023622047243"},
      {"crank off axis", with("xyz=\"0.0508 0 0\"", "xyz=\"0.0508 0.01 0\""),
       "t.urdf: joint 'pin' origin xyz: expected (r 0 0) along the crank, got (0.0508 0.01 0)"},
      {"speed zero", with("speed=\"100\"", "speed=\"0\""),
       "t.urdf: line 7: <drive>: speed: expected in (0, 1e6] rad/s, got 0"},
      {"speed huge", with("speed=\"100\"", "speed=\"2e6\""),
       "t.urdf: line 7: <drive>: speed: expected in (0, 1e6] rad/s, got 2000000"},
      {"no drive", with("<drive speed=\"100\"/>", ""), "t.urdf: missing required element <drive>"},
      {"unknown bc", with("type=\"slider_end\"", "type=\"slider_end\" boundary=\"clamped\""),
       "t.urdf: line 20: <loop_joint>: boundary: expected slider or pinned, got 'clamped'"},
      {"no loop", with("<loop_joint name=\"b\" type=\"slider_end\" link=\"rod\" slider=\"slider\"/>", ""),
       "t.urdf: missing required element <loop_joint>"},
      {"wrong slider", with("slider=\"slider\"", "slider=\"piston\""),
       "t.urdf: line 20: <loop_joint>: slider: no link named 'piston'"},
      {"partial motor", with("<drive speed=\"100\"/>", "<drive speed=\"100\" stall_torque=\"5\"/>"),
       "t.urdf: line 7: <drive>: a motor drive needs stall_torque, free_speed and flywheel_inertia together"},
      {"motor free speed",
       with("<drive speed=\"100\"/>",
            "<drive speed=\"100\" stall_torque=\"5\" free_speed=\"0\" flywheel_inertia=\"0.1\"/>"),
       "t.urdf: line 7: <drive>: free_speed: expected in (0, 1e6] rad/s, got 0"},
      {"gravity g", with("<robot name=\"t\">", "<robot name=\"t\"><gravity g=\"-1\"/>"),
       "t.urdf: line 2: <gravity>: g: expected in (0, 1e3] m/s^2, got -1"},
      {"piston on the rod",
       with("second_moment=\"1.35492e-10\"/>", "second_moment=\"1.35492e-10\"/><piston_load friction=\"0.1\"/>"),
       "t.urdf: line 10: <piston_load>: must be a direct child of the slider's <link name=\"slider\">"},
      {"piston table lengths",
       with("</inertial></link>", "</inertial><piston_load gas_theta_deg=\"0 90\" gas_force=\"1\"/></link>"),
       "t.urdf: line 15: <piston_load>: gas_theta_deg and gas_force: expected as many angles as forces, got 2 and 1"},
      {"piston angles order",
       with("</inertial></link>", "</inertial><piston_load gas_theta_deg=\"0 90 45\" gas_force=\"1 2 3\"/></link>"),
       "t.urdf: line 15: <piston_load>: gas_theta_deg: expected ascending angles in [0, 360), got 45 at position 3"},
      {"piston angle 360",
       with("</inertial></link>", "</inertial><piston_load gas_theta_deg=\"0 360\" gas_force=\"1 2\"/></link>"),
       "t.urdf: line 15: <piston_load>: gas_theta_deg: expected ascending angles in [0, 360), got 360 at position 2"},
      {"piston list",
       with("</inertial></link>", "</inertial><piston_load gas_theta_deg=\"0 90\" gas_force=\"1 x\"/></link>"),
       "t.urdf: line 15: <piston_load>: gas_force: expected finite numbers separated by spaces, got 'x'"},
      {"piston friction", with("</inertial></link>", "</inertial><piston_load friction=\"-0.1\"/></link>"),
       "t.urdf: line 15: <piston_load>: friction: expected in [0, 10], got -0.1"},
      {"negative slider mass", with("<mass value=\"0.5\"/>", "<mass value=\"-2\"/>"),
       "t.urdf: link 'slider' <inertial><mass value>: expected in [0, 1e15] kg, got -2"},
      {"crank axis",
       with("<child link=\"crank\"/><axis xyz=\"0 0 1\"/>", "<child link=\"crank\"/><axis xyz=\"0 1 0\"/>"),
       "t.urdf: joint 'drive_joint' axis: expected (0 0 1) for the crank (counter-clockwise about +Z), got (0 1 0)"},
      {"huge attribute", with("density=\"7747.96\"", "density=\"" + std::string(100000, '9') + "x\""),
       (F + "density: expected a number, got '9999999999999999999999999999999999999999...(100001 bytes)'")},
      {"joint without parent", with("<parent link=\"world\"/><child link=\"crank\"/>", "<child link=\"crank\"/>"),
       "t.urdf: line 5: <joint>: missing <parent link=...>"},
      {"joint without name", with("<joint name=\"pin\" type", "<joint type"),
       "t.urdf: line 12: <joint>: missing required attribute name"},
      {"unknown child link", with("<child link=\"rod\"/>", "<child link=\"rdo\"/>"),
       "t.urdf: not a valid URDF: Failed to build tree: child link [rdo] of joint [pin] not found"},
      {"deep nesting", with("<link name=\"world\"/>", nested(2000)), "t.urdf: elements nested 2001 deep (limit 64)"},
      {"quasi-static without modes",
       with("second_moment=\"1.35492e-10\"",
            "second_moment=\"1.35492e-10\" rayleigh_beta=\"0.002\" quasi_static_above=\"3e4\""),
       "t.urdf: quasi_static_above: needs modal reduction (modes > 0), got 30000 with modes 0"},
      {"quasi-static negative",
       with("second_moment=\"1.35492e-10\"", "second_moment=\"1.35492e-10\" modes=\"1\" quasi_static_above=\"-1\""),
       F + "quasi_static_above: expected 0 (none) or in (0, 1e9] rad/s, got -1"},
      {"quasi-static undamped",
       with("second_moment=\"1.35492e-10\"", "second_moment=\"1.35492e-10\" modes=\"1\" quasi_static_above=\"3e4\""),
       "t.urdf: quasi_static_above: needs Rayleigh damping (the shapes follow it), got 30000 with rayleigh_alpha = "
       "rayleigh_beta = 0"},
      // urdfdom logs some of the file's text as a printf format: '%n' crashed it (fuzzer, CI run of 1656b21).
      {"percent in a number", with("<origin xyz=\"0.0508 0 0\"/>", "<origin xyz=\"%n%n%n\"/>"),
       "t.urdf: line 13: <origin>: xyz='%n%n%n': '%' is refused in model files (urdfdom would read it as a printf "
       "format)"},
      {"percent entity in a name", with("<joint name=\"pin\"", "<joint name=\"p&#37;s\""),
       "t.urdf: line 12: <joint>: name='p%s': '%' is refused in model files (urdfdom would read it as a printf "
       "format)"},
      {"percent in text", with("<link name=\"crank\"/>", "<link name=\"crank\">%s</link>"),
       "t.urdf: line 4: <link>: text '%s': '%' is refused in model files (urdfdom would read it as a printf format)"},
  };
  expect_each_refused(cases);
}

TEST(ModelLoader, RefusesMissingFilesAndDirectories) {
  try {
    load_model("/nonexistent/model.urdf");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/model.urdf: cannot open model file: No such file or directory");
  }
  try {
    load_model(FLEXCRANK_MODELS_DIR);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), std::string(FLEXCRANK_MODELS_DIR) + ": is a directory, expected a model file");
  }
}

// The honour-or-refuse table of README "Model file", a case per row. Each
// edit is one a URDF user makes; what the slider-crank cannot honour is
// refused with the element's line, the attribute and the value.
TEST(ModelFileTable, RefusesWhatTheSliderCrankCannotHonour) {
  const std::vector<Bad> cases = {
      {"pin rpy", with("<origin xyz=\"0.0508 0 0\"/>", "<origin xyz=\"0.0508 0 0\" rpy=\"0 0 0.3\"/>"),
       "t.urdf: line 13: <origin>: rpy: expected 0 0 0 for joint 'pin' (the slider-crank's frames are not rotated), "
       "got (0 0 0.3)"},
      {"guide rpy", with("<child link=\"slider\"/>", "<child link=\"slider\"/><origin rpy=\"0 0 0.3\"/>"),
       "t.urdf: line 17: <origin>: rpy: expected 0 0 0 for joint 'guide' (the slider-crank's frames are not "
       "rotated), got (0 0 0.3)"},
      {"crank pivot off O", with("<child link=\"crank\"/>", "<child link=\"crank\"/><origin xyz=\"0.1 0.05 0\"/>"),
       "t.urdf: line 6: <origin>: xyz: expected 0 0 0 for the crank joint 'drive_joint' (its pivot is the origin O, "
       "on the slider axis), got (0.1 0.05 0)"},
      {"rod mass", with("<link name=\"rod\">", "<link name=\"rod\"><inertial><mass value=\"5\"/></inertial>"),
       "t.urdf: line 9: <mass>: value: expected rho A L = 0.317415{digits} from <flexible> (the rod's inertia comes "
       "from "
       "its density and section), got 5"},
      {"rod centre", with("<link name=\"rod\">", "<link name=\"rod\"><inertial><origin xyz=\"0 0 0\"/></inertial>"),
       "t.urdf: line 9: <origin>: xyz: expected the rod's centre L / 2 = 0.127 from <flexible> (the rod's inertia "
       "comes from its density and section), got 0"},
      {"rod izz",
       with("<link name=\"rod\">",
            "<link name=\"rod\"><inertial><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" "
            "izz=\"1\"/></inertial>"),
       "t.urdf: line 9: <inertia>: izz: expected rho A L^3 / 12 + rho I L = 0.00170679{digits} from <flexible> (the "
       "rod's "
       "inertia comes from its density and section), got 1"},
      {"crank centre of mass",
       with("<link name=\"crank\"/>",
            "<link name=\"crank\"><inertial><origin xyz=\"0.01 0 0\"/><mass "
            "value=\"1\"/></inertial></link>"),
       "t.urdf: line 4: <origin>: xyz: expected 0 0 0 for the crank's centre of mass (on its axis: a balanced "
       "crank), got (0.01 0 0)"},
      {"joint damping",
       with("<child link=\"rod\"/>", "<child link=\"rod\"/><dynamics damping=\"0.5\" friction=\"0.1\"/>"),
       "t.urdf: line 13: <dynamics>: damping: expected 0 for joint 'pin' (joint damping and friction are not in the "
       "slider-crank model; the slider's friction is <piston_load friction>), got 0.5"},
      {"joint friction", with("<child link=\"slider\"/>", "<child link=\"slider\"/><dynamics friction=\"0.1\"/>"),
       "t.urdf: line 17: <dynamics>: friction: expected 0 for joint 'guide' (joint damping and friction are not in "
       "the slider-crank model; the slider's friction is <piston_load friction>), got 0.1"},
      {"mimic", with("<child link=\"rod\"/>", "<child link=\"rod\"/><mimic joint=\"drive_joint\"/>"),
       "t.urdf: line 13: <mimic>: refused for joint 'pin' (the slider-crank has one degree of freedom, set by its "
       "drive)"},
      {"revolute crank that cannot turn",
       with("<joint name=\"drive_joint\" type=\"continuous\">\n    <parent link=\"world\"/>",
            "<joint name=\"drive_joint\" type=\"revolute\">\n    <limit lower=\"0\" upper=\"3\" effort=\"1\" "
            "velocity=\"0\"/><parent link=\"world\"/>"),
       "t.urdf: line 6: <limit>: lower, upper: joint 'drive_joint' turns fully every revolution, so it needs upper - "
       "lower >= 2 pi (or type continuous), got [0, 3]"},
      {"crank velocity limit",
       with("<joint name=\"drive_joint\" type=\"continuous\">",
            "<joint name=\"drive_joint\" type=\"continuous\"><limit effort=\"0\" velocity=\"50\"/>"),
       "t.urdf: line 5: <limit>: velocity: joint 'drive_joint''s limit 50 rad/s is below the drive's speed 100 rad/s"},
      {"guide too short", with("lower=\"0\" upper=\"1\"", "lower=\"0\" upper=\"0.3\""),
       "t.urdf: line 18: <limit>: lower, upper: the slider travels over [0.2032, 0.3048] m on joint 'guide' (L -+ "
       "r), outside its limits [0, 0.3]"},
      {"extra body",
       with("<loop_joint",
            "<link name=\"weight\"/><joint name=\"w\" type=\"fixed\"><parent link=\"crank\"/><child "
            "link=\"weight\"/></joint>\n  <loop_joint"),
       "t.urdf: line 20: <link>: link 'weight' is not part of the slider-crank (its links are world, crank, rod, "
       "slider): extra bodies are refused"},
      {"unknown element", with("<link name=\"crank\"/>", "<link name=\"crank\"><inertia izz=\"1\"/></link>"),
       "t.urdf: line 4: <inertia>: unknown element in <link> (expected one of collision, flexible, inertial, "
       "piston_load, visual)"},
  };
  expect_each_refused(cases);
}

// The physics a spec carries, to compare two loads of edited files.
void expect_same_physics(const MechanismSpec& a, const MechanismSpec& b, const std::string& name) {
  EXPECT_EQ(a.L, b.L) << name;
  EXPECT_EQ(a.r, b.r) << name;
  EXPECT_EQ(a.E, b.E) << name;
  EXPECT_EQ(a.rho, b.rho) << name;
  EXPECT_EQ(a.A, b.A) << name;
  EXPECT_EQ(a.I, b.I) << name;
  EXPECT_EQ(a.Omega, b.Omega) << name;
  EXPECT_EQ(a.slider_mass, b.slider_mass) << name;
  EXPECT_EQ(a.motor.torque_driven, b.motor.torque_driven) << name;
  EXPECT_EQ(a.motor.flywheel_inertia, b.motor.flywheel_inertia) << name;
  EXPECT_EQ(a.piston.friction, b.piston.friction) << name;
  EXPECT_EQ(a.gravity, b.gravity) << name;
  EXPECT_EQ(a.bc, b.bc) << name;
}

// Rows that are honoured as the same physics or have no effect on the
// dynamics: accepted, and the spec is the unedited file's.
TEST(ModelFileTable, AcceptsWhatHasNoEffectOnTheDynamics) {
  const double m = 7747.96 * 1.6129e-4 * 0.254, izz = m * 0.254 * 0.254 / 12 + 7747.96 * 1.35492e-10 * 0.254;
  const std::string rod_inertial = "<link name=\"rod\"><inertial><origin xyz=\"0.127 0 0\"/><mass value=\"" +
                                   format_number(m) +
                                   "\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" "
                                   "izz=\"" +
                                   format_number(izz) + "\"/></inertial>";
  const std::vector<std::pair<const char*, std::string>> cases = {
      {"visual, collision, material",
       with("<link name=\"crank\"/>",
            "<material name=\"steel\"><color rgba=\"0.5 0.5 0.5 1\"/></material><link name=\"crank\"><visual><geometry>"
            "<box size=\"0.05 0.01 0.01\"/></geometry><material name=\"steel\"/></visual><collision><geometry><box "
            "size=\"0.05 0.01 0.01\"/></geometry></collision></link>")},
      {"rod inertial that agrees with <flexible>", with("<link name=\"rod\">", rod_inertial)},
      {"crank inertia at prescribed speed",
       with("<link name=\"crank\"/>",
            "<link name=\"crank\"><inertial><mass value=\"2\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" "
            "iyz=\"0\" izz=\"10\"/></inertial></link>")},
      {"root inertial", with("<link name=\"world\"/>",
                             "<link name=\"world\"><inertial><mass value=\"100\"/><inertia ixx=\"1\" ixy=\"0\" "
                             "ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>")},
      {"slider inertia and centre of mass",
       with("<mass value=\"0.5\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>",
            "<origin xyz=\"0.02 0.01 0\"/><mass value=\"0.5\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" "
            "iyz=\"0\" izz=\"3\"/>")},
      {"zero dynamics, calibration, safety controller, effort",
       with("<limit lower=\"0\" upper=\"1\" effort=\"0\" velocity=\"0\"/>",
            "<limit lower=\"0\" upper=\"1\" effort=\"50\" velocity=\"0\"/><dynamics damping=\"0\" "
            "friction=\"0\"/><calibration rising=\"0.1\"/><safety_controller k_velocity=\"1\" soft_lower_limit=\"0\" "
            "soft_upper_limit=\"1\"/>")},
      {"revolute crank with a full turn",
       with("<joint name=\"drive_joint\" type=\"continuous\">",
            "<joint name=\"drive_joint\" type=\"revolute\"><limit lower=\"-4\" upper=\"4\" effort=\"0\" "
            "velocity=\"200\"/>")},
      {"transmission", with("<loop_joint", "<transmission name=\"t1\"/>\n  <loop_joint")},
  };
  const MechanismSpec reference = parse_model(kTemplate, "t.urdf");
  for (const auto& [name, text] : cases) {
    try {
      expect_same_physics(parse_model(text, "t.urdf"), reference, name);
    } catch (const InputError& e) {
      ADD_FAILURE() << name << ": " << e.what();
    }
  }
}

// A motor drives the crank and its flywheel on one shaft: the crank's own
// inertia about its axis adds to flywheel_inertia (the decision of the
// table: sum, not refuse).
TEST(ModelFileTable, CrankInertiaJoinsAMotorsFlywheel) {
  const std::string motor = with("<drive speed=\"100\"/>",
                                 "<drive speed=\"100\" stall_torque=\"20\" free_speed=\"200\" "
                                 "flywheel_inertia=\"0.05\"/>");
  const MechanismSpec bare = parse_model(motor, "t.urdf");
  std::string heavy = motor;
  heavy.replace(heavy.find("<link name=\"crank\"/>"), 20,
                "<link name=\"crank\"><inertial><mass value=\"2\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" "
                "iyz=\"0\" izz=\"0.01\"/></inertial></link>");
  const MechanismSpec s = parse_model(heavy, "t.urdf");
  EXPECT_TRUE(s.motor.torque_driven);
  EXPECT_EQ(bare.motor.flywheel_inertia, 0.05);
  EXPECT_DOUBLE_EQ(s.motor.flywheel_inertia, 0.06);
}

}  // namespace
}  // namespace flexcrank::model
