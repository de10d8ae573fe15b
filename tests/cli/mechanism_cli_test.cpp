// flexcrank mechanism as a user drives it: every bundled mechanism runs and
// reports its model, run and joints; a limit crossed is valid: false with a
// warning; a mechanism that cannot be assembled or a wrong option is bad
// input (exit 2); a change point driven through is a numerical failure
// (exit 3) with the time reached; neither leaves an output file.
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "support/four_bar.h"
#include "support/incline.h"
#include "support/rigid_slider_crank.h"

namespace flexcrank::testing {
namespace {

std::string model(const std::string& name) {
  return std::string(FLEXCRANK_MODELS_DIR) + "/" + name + ".urdf";
}

std::string write_model(const std::string& name, const std::string& text) {
  const std::string path = temp_dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// How many times `what` occurs in `text`.
int occurrences(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(MechanismCli, RunsEveryBundledMechanism) {
  // Degrees of freedom besides the drive, flexible links and loops. The
  // flexible arm: 2 joints and 8 planar nodes of 3 coordinates each; the
  // flexible four-bar: the coupler's root pin, the rocker and 8 planar
  // nodes, less the loop's 2 equations.
  struct Counts {
    int dof;
    size_t flexible, loops;
  };
  const std::map<std::string, Counts> expected = {{"rigid_slider_crank", {0, 0, 1}},
                                                  {"offset_slider_crank", {0, 0, 1}},
                                                  {"four_bar", {0, 0, 1}},
                                                  {"two_link_arm", {1, 0, 0}},
                                                  {"two_link_arm_flexible", {26, 1, 0}},
                                                  {"four_bar_flexible", {24, 1, 1}},
                                                  // The slider-crank files of `corotational` (planar_slider_crank): the
                                                  // crank pin and 8 planar nodes less the slider loop's equation; the
                                                  // compressor's motor and piston add two, its pin loop one equation.
                                                  {"fung_chen_1997", {24, 1, 1}},
                                                  {"fung_chen_1997_light", {24, 1, 1}},
                                                  {"fung_chen_1997_compressor", {25, 1, 1}}};
  for (const auto& [name, counts] : expected) {
    const std::string csv = temp_dir() + "/samples.csv";
    const Outcome o = run("mechanism " + model(name) + " --json --samples 90 --out " + csv);
    ASSERT_EQ(o.status, 0) << name << ": " << o.err;
    const nlohmann::json j = nlohmann::json::parse(o.out);
    EXPECT_EQ(j["schema"], "flexcrank.mechanism/10");
    EXPECT_EQ(j["model"]["name"], name);
    EXPECT_TRUE(j["valid"].get<bool>()) << name;
    EXPECT_EQ(j["run"]["periods"], 1);
    // Closed to the assembly tolerance (1e-10 of the mechanism's size).
    EXPECT_LT(j["run"]["assembly_residual_m"].get<double>(), 1e-10) << name;
    EXPECT_EQ(j["model"]["degrees_of_freedom"], counts.dof) << name;
    EXPECT_EQ(j["flexible_links"].size(), counts.flexible) << name;
    EXPECT_EQ(j["loops"].size(), counts.loops) << name;
    // A loop carries load (the links' weights and inertia at least).
    for (const nlohmann::json& l : j["loops"]) EXPECT_GT(l["reaction_max_N"].get<double>(), 0) << name;
    const std::string text = slurp(csv), header = text.substr(0, text.find('\n') + 1);
    EXPECT_EQ(count_lines(text), 1 + 91) << name;  // header and t = 0 .. t_end
    EXPECT_EQ(occurrences(header, ",Rx_"), static_cast<int>(j["joints"].size() + counts.loops)) << name;
    // Per flexible link: its deflection and largest stress, then N, Q,
    // M_a, M_b per sub-element (4 three-node elements: 8).
    EXPECT_EQ(occurrences(header, ",defl_"), static_cast<int>(counts.flexible)) << name;
    EXPECT_EQ(occurrences(header, ",stress_"), static_cast<int>(counts.flexible)) << name;
    EXPECT_EQ(occurrences(header, ",M_b_"), static_cast<int>(8 * counts.flexible)) << name;
    if (counts.flexible > 0) {
      EXPECT_NE(header.find("_8\n"), std::string::npos) << name;
      const int element = j["flexible_links"][0]["peak_stress_element"].get<int>();
      EXPECT_GE(element, 1) << name;
      EXPECT_LE(element, 8) << name;
    }
  }
}

TEST(MechanismCli, TextReportNamesTheJointsAndTheDrive) {
  const Outcome o = run("mechanism " + model("four_bar"));
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(o.out.find("Mechanism four_bar"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("joint rocker_pivot: q "), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("drive force: "), std::string::npos) << o.out;
}

TEST(MechanismCli, ALimitCrossedIsValidFalseWithAWarning) {
  // The rocker swings -0.126 .. 0.572 rad about its drawn pose.
  std::string text = slurp(model("four_bar"));
  const std::string range = "lower=\"-1.5\" upper=\"1.5\"";
  text.replace(text.find(range), range.size(), "lower=\"-1.5\" upper=\"0.5\"");
  const Outcome o = run("mechanism " + write_model("narrow.urdf", text) + " --json");
  ASSERT_EQ(o.status, 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_FALSE(j["valid"].get<bool>());
  ASSERT_EQ(j["limit_crossings"].size(), 1u);
  EXPECT_EQ(j["limit_crossings"][0]["joint"], "rocker_pivot");
  EXPECT_EQ(j["limit_crossings"][0]["limit"], "range");
  EXPECT_NE(o.err.find("warning: joint 'rocker_pivot' crosses its range limit 0.5 at t = "), std::string::npos)
      << o.err;
}

TEST(MechanismCli, ChangePointIsANumericalFailureWithTheTime) {
  const std::string path = write_model("change_point.urdf", four_bar_xml(0.1, 0.25, 0.2, 0.35));
  const std::string csv = temp_dir() + "/never.csv";
  const Outcome o = run("mechanism " + path + " --out " + csv);
  EXPECT_EQ(o.status, 3) << o.err;
  EXPECT_EQ(count_lines(o.err), 1) << o.err;
  EXPECT_NE(o.err.find("numerical failure: mechanism: loses a degree of freedom at t = 0.31415"), std::string::npos)
      << o.err;
  EXPECT_TRUE(o.out.empty()) << o.out;
  EXPECT_FALSE(std::ifstream(csv).good());
}

// Painleve's paradox: a cart of 10 g on a rough rail (coefficient 10)
// carrying a 1 kg pole pinned at its base, leaning 0.5 rad above the rail.
// With the cart nearly massless the pin pushes along the pole, so a
// friction F on the cart adds F tan(0.5) to the rail's normal force N:
// moving backwards at 1 m/s (tanh(-100) = -1) the law asks
// N = N0 + 10 tan(0.5) |N| with N0 > 0, which no N meets (10 tan(0.5) =
// 5.5 > 1). A numerical failure, named, with nothing written.
TEST(MechanismCli, FrictionNoNormalForceMeetsIsANumericalFailure) {
  const std::string path = write_model(
      "cart.urdf",
      "<robot name='cart'><link name='world'/><gravity g='9.81'/><link name='cart'><inertial><mass value='0.01'/>"
      "<inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0'/></inertial></link><joint name='rail' "
      "type='prismatic'><parent link='world'/><child link='cart'/><axis xyz='1 0 0'/><limit lower='-100' "
      "upper='100' effort='0' velocity='0'/><dynamics friction='0' friction_coefficient='10' "
      "friction_speed='0.01'/></joint><link name='pole'><inertial><origin xyz='1 0 0'/><mass value='1'/><inertia "
      "ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0.01'/></inertial></link><joint name='hinge' "
      "type='continuous'><parent link='cart'/><child link='pole'/><origin rpy='0 0 0.5'/><axis xyz='0 0 "
      "1'/></joint></robot>");
  const std::string start =
      write_model("cart_backwards.state", "flexcrank-mechanism-state,1\nt,0\njoint,rail,0,-1\njoint,hinge,0,0\n");
  const std::string csv = temp_dir() + "/painleve.csv";
  const Outcome o = run("mechanism " + path + " --start " + start + " --t-end 0.01 --out " + csv);
  EXPECT_EQ(o.status, 3) << o.err;
  EXPECT_EQ(count_lines(o.err), 1) << o.err;
  EXPECT_NE(o.err.find("numerical failure: the guide of joint 'rail': no normal force is consistent with its "
                       "friction at t = 0 s"),
            std::string::npos)
      << o.err;
  EXPECT_FALSE(std::ifstream(csv).good());
  // Forwards the friction takes from N instead: the same start runs.
  const std::string forwards =
      write_model("cart_forwards.state", "flexcrank-mechanism-state,1\nt,0\njoint,rail,0,1\njoint,hinge,0,0\n");
  EXPECT_EQ(run("mechanism " + path + " --start " + forwards + " --t-end 0.01").status, 0);
}

// A pendulum under gravity and a torque table by time (period 0.5 s), its
// pivot's <dynamics> given.
std::string torqued_pendulum(const std::string& dynamics) {
  return "<robot name='p'><link name='world'/><gravity/><link name='bob'><inertial><origin xyz='0.3 0 0'/>"
         "<mass value='1'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0.01'/></inertial></link>"
         "<joint name='pivot' type='continuous'><parent link='world'/><child link='bob'/><axis xyz='0 0 1'/>"
         "<effort_table by='time' period='0.5' time='0 0.25' effort='1 -1'/>" +
         dynamics + "</joint></robot>";
}

// A pendulum under a torque table by time runs for --periods of the table;
// the JSON's ledger closes the balance and the CSV carries it.
TEST(MechanismCli, EffortTablesAndTheLedgerReachTheOutputs) {
  const std::string path =
      write_model("torqued.urdf", torqued_pendulum("<dynamics damping='0.01' friction='0.02' friction_speed='0.01'/>"));
  const std::string csv = temp_dir() + "/torqued.csv";
  const Outcome o = run("mechanism " + path + " --periods 2 --samples 20 --json --out " + csv);
  ASSERT_EQ(o.status, 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_DOUBLE_EQ(j["run"]["t_end_s"].get<double>(), 1.0);
  EXPECT_EQ(j["model"]["effort_tables"][0]["by"], "time");
  EXPECT_EQ(j["model"]["joints"][0]["damping"], 0.01);
  // The pendulum's pivot holds it (its weight 9.8 N, and more as it swings).
  EXPECT_GT(j["joints"][0]["reaction_max_N"].get<double>(), 9);
  const nlohmann::json& e = j["run"]["energy"];
  EXPECT_GT(e["damping_dissipation_J"].get<double>(), 0);
  EXPECT_GT(e["friction_dissipation_J"].get<double>(), 0);
  // The balance at the last sample from the reported parts, to the ledger's
  // 1e-6 of the gross work.
  const double in = e["drive_work_J"].get<double>() + e["effort_work_J"].get<double>() -
                    e["damping_dissipation_J"].get<double>() - e["friction_dissipation_J"].get<double>();
  EXPECT_NEAR(e["mechanical_energy_change_J"].get<double>(), in, 1e-6 * e["gross_work_J"].get<double>());
  EXPECT_LE(e["balance_residual_J"].get<double>(), 1e-6 * e["gross_work_J"].get<double>());
  const std::string text = slurp(csv);
  EXPECT_NE(text.find(",q_pivot,u_pivot,Rx_pivot,Ry_pivot,"), std::string::npos) << text.substr(0, 200);
  EXPECT_NE(
      text.find(",drive_work_J,effort_work_J,damping_dissipation_J,friction_dissipation_J,structural_dissipation_J\n"),
      std::string::npos);
  // A motor turns at no fixed speed: its run is a turn of its joint from
  // rest (sampled in its angle), or --t-end.
  std::string motor = slurp(model("four_bar"));
  const std::string drive = "<drive speed=\"20\"/>";
  ASSERT_NE(motor.find(drive), std::string::npos);
  motor.replace(motor.find(drive), drive.size(), "<drive stall_torque=\"2\" free_speed=\"30\"/>");
  const Outcome m = run("mechanism " + write_model("motor.urdf", motor) + " --json");
  ASSERT_EQ(m.status, 0) << m.err;
  const nlohmann::json turn = nlohmann::json::parse(m.out);
  EXPECT_EQ(turn["run"]["periodic_in"], "angle");
  EXPECT_NEAR(turn["joints"][0]["q_max"].get<double>(), 2 * M_PI, 1e-10);
  EXPECT_EQ(run("mechanism " + write_model("motor.urdf", motor) + " --t-end 0.2").status, 0);
}

// A block sliding down a 30-degree incline against friction of
// coefficient 0.2: the JSON reports the coefficient and the friction's
// dissipation, mu m g cos(30) times the distance slid (3.4 N over 0.144 m
// in 0.3 s; the regularised start, below 1e-5 m/s, takes a few
// microseconds and changes it by far less than the 1e-4 allowed).
TEST(MechanismCli, GuideFrictionCoefficientReachesTheOutputs) {
  const Outcome o =
      run("mechanism " + write_model("incline.urdf", flexcrank::testing::incline_xml()) + " --t-end 0.3 --json");
  ASSERT_EQ(o.status, 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["model"]["joints"][0]["friction_coefficient"]["value"], 0.2);
  EXPECT_EQ(j["model"]["joints"][0]["friction_coefficient"]["friction_speed"], 1e-5);
  EXPECT_EQ(j["model"]["joints"][0]["friction_coefficient"]["normal_force"], "balance");
  const double slid = -j["joints"][0]["q_min"].get<double>();
  const double friction = 0.2 * 2 * 9.81 * std::sqrt(0.75) * slid;
  EXPECT_NEAR(j["run"]["energy"]["friction_dissipation_J"].get<double>(), friction, 1e-4 * friction);
}

// A rigid rod on the piston: its guide's normal force is the reaction, said
// so in the JSON, and the ledger balances with the friction it scales over
// a turn (rk-merson at the default 1e-10: measured 2e-10 of the gross work).
TEST(MechanismCli, RigidRodsGuideRubsByItsReaction) {
  const Outcome o =
      run("mechanism " + write_model("rigid_slider_crank.urdf", flexcrank::testing::rigid_slider_crank_xml()) +
          " --samples 36 --json");
  ASSERT_EQ(o.status, 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  const nlohmann::json& guide = j["model"]["joints"][1];
  ASSERT_EQ(guide["name"], "guide");
  EXPECT_EQ(guide["friction_coefficient"]["normal_force"], "reaction");
  const nlohmann::json& e = j["run"]["energy"];
  EXPECT_GT(e["friction_dissipation_J"].get<double>(), 0);
  EXPECT_LE(e["balance_residual_J"].get<double>(), 1e-6 * e["gross_work_J"].get<double>());
}

// A CSV's columns by name.
std::map<std::string, std::vector<double>> columns(const std::string& text) {
  std::istringstream in(text);
  std::string line, name;
  std::getline(in, line);
  std::vector<std::string> names;
  std::istringstream header(line);
  while (std::getline(header, name, ',')) names.push_back(name);
  std::map<std::string, std::vector<double>> out;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    for (size_t k = 0; k < names.size() && std::getline(row, name, ','); ++k) out[names[k]].push_back(std::stod(name));
  }
  return out;
}

// Each (mechanism column, corotational column) pair agrees over the rows
// within `tolerance` of the corotational channel's largest magnitude.
void expect_same_channels(const std::string& mechanism_csv, const std::string& corotational_csv,
                          const std::vector<std::pair<std::string, std::string>>& channels, size_t rows,
                          double tolerance) {
  const auto a = columns(slurp(mechanism_csv)), b = columns(slurp(corotational_csv));
  for (const auto& [x, y] : channels) {
    ASSERT_EQ(b.at(y).size(), rows) << y;
    ASSERT_GE(a.at(x).size(), rows) << x;
    double largest = 0, worst = 0;
    for (size_t i = 0; i < rows; ++i) {
      largest = std::max(largest, std::abs(b.at(y)[i]));
      worst = std::max(worst, std::abs(a.at(x)[i] - b.at(y)[i]));
    }
    EXPECT_GT(largest, 0) << y;
    EXPECT_LT(worst, tolerance * largest) << x << " against " << y << ": " << worst << " of " << largest;
  }
}

// The rod of the seed (4 three-node elements) for `mechanism`, its
// Rayleigh damping's attributes given; the crank carries it at (0.0508 0).
std::string seed_rod(const std::string& damping) {
  return "<link name='rod'><flexible length='0.254' elements='4' youngs_modulus='2.0684e11' poisson_ratio='0.3' "
         "shear_coefficient='0.85' density='7747.96' area='1.6129e-4' second_moment='1.35492e-10' " +
         damping +
         "/></link><joint name='crank_pin' type='continuous'><parent link='crank'/><child link='rod'/><origin "
         "xyz='0.0508 0 0'/><axis xyz='0 0 1'/></joint>";
}

// The channels of one system read by both commands (corotational runs the
// planar mechanism that mechanism builds from the same file), each with
// what rounding leaves: from the same state, stopped at the same times,
// both integrate the same steps, so that the crank's speed and torque
// agree to rounding, the shapes to rounding amplified by the rod's
// bending, the axial force by its axial stiffness (EA / N ~ 1e5), the
// reactions also by their two formulas (mechanism: Simbody's mobilizer
// reactions and loop multipliers; corotational: Newton on the end nodes).
struct Channel {
  std::string mechanism, corotational;
  double rounding;
};
const std::vector<Channel> kSameSystemChannels = {
    {"u_crank_drive", "omega_rad_s", 1e-12},     {"drive_force", "crank_torque_Nm", 1e-12},
    {"defl_rod", "midspan_deflection_m", 1e-10}, {"M_a_rod_4", "M_a_4", 1e-10},
    {"stress_rod", "peak_stress_Pa", 1e-9},      {"N_rod_1", "N_1", 1e-7},
    {"Ry_slider_guide", "guide_normal_N", 1e-7}, {"Ry_slider_end", "R_By_N", 1e-7}};

void expect_rounding_apart(const std::string& mechanism_csv, const std::string& corotational_csv, size_t rows,
                           const std::vector<Channel>& channels = kSameSystemChannels) {
  for (const Channel& c : channels) {
    SCOPED_TRACE(c.mechanism);
    expect_same_channels(mechanism_csv, corotational_csv, {{c.mechanism, c.corotational}}, rows, c.rounding);
  }
}

// The seed's slider-crank written for `mechanism`: the rod a flexible link
// whose tip a slider loop keeps on the x axis, the slider massless (a
// crank of some mass at constant speed and no gravity change nothing).
// Over the first turn from the same rigid start it is `corotational`'s
// mechanism: the same rod (Rayleigh beta 2e-5), the same closure, so the
// same numbers to the two integrations' error (CPodes at 1e-10 on
// different coordinates; measured 1e-8 to 3e-7 of each channel's largest
// value, 1e-5 allowed).
TEST(MechanismCli, SliderLoopAtTheRodsTipIsCorotationalsMechanism) {
  const std::string xml =
      "<robot name='seed'><link name='world'/><link name='crank'><inertial><origin xyz='0.0254 0 0'/><mass "
      "value='0.1'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='1e-4'/></inertial></link><joint "
      "name='crank_drive' type='continuous'><parent link='world'/><child link='crank'/><axis xyz='0 0 1'/><drive "
      "speed='100'/></joint>" +
      seed_rod("rayleigh_beta='2e-5'") +
      "<loop_joint name='slider_end' type='slider' link1='world' point1='0 0' axis='1 0' link2='rod' "
      "point2='0.254 0'/></robot>";
  const std::string mech = temp_dir() + "/mechanism.csv", coro = temp_dir() + "/corotational.csv";
  ASSERT_EQ(run("mechanism " + write_model("seed.urdf", xml) + " --samples 100 --out " + mech).status, 0);
  ASSERT_EQ(run("corotational " + model("fung_chen_1997") +
                " --damping 0,2e-5 --gravity off --periods 1 --samples 100 --out " + coro)
                .status,
            0);
  // corotational: the turn's 100 crank angles from 0.
  expect_same_channels(mech, coro,
                       {{"defl_rod", "midspan_deflection_m"},
                        {"stress_rod", "peak_stress_Pa"},
                        {"drive_force", "crank_torque_Nm"},
                        {"Ry_slider_end", "guide_normal_N"},
                        {"N_rod_1", "N_1"},
                        {"Q_rod_1", "Q_1"},
                        {"M_a_rod_3", "M_a_3"},
                        {"M_a_rod_8", "M_a_8"}},
                       100, 1e-5);
  // The bundled file itself, read by both commands with the same options
  // (mechanism through planar_slider_crank; its gravity is off already),
  // here with the 2-node element: one system, the same numbers to
  // rounding (measured: deflection 3e-14, M 4e-13, axial force 1.4e-10,
  // the guide's force 2.8e-10, the prescribed crank's torque, from the
  // motion's multipliers, 3.7e-10).
  const std::string options = " --damping 0,2e-5 --element 2-node --samples 100 --out ";
  ASSERT_EQ(run("mechanism " + model("fung_chen_1997") + options + mech).status, 0);
  ASSERT_EQ(run("corotational " + model("fung_chen_1997") + " --periods 1" + options + coro).status, 0);
  expect_rounding_apart(mech, coro, 100,
                        {{"defl_rod", "midspan_deflection_m", 1e-10},
                         {"M_a_rod_4", "M_a_4", 1e-10},
                         {"drive_force", "crank_torque_Nm", 1e-8},
                         {"Ry_slider_end", "guide_normal_N", 1e-7},
                         {"N_rod_1", "N_1", 1e-7}});
}

// The bundled compressor written for `mechanism`: a motor with the
// flywheel as the crank's inertia, the gas table as an effort table by
// angle on the guide (towards the crank: negative), the piston's Coulomb
// friction as the guide's friction coefficient, the 0.5 kg piston pinned
// to the rod's tip by a loop, gravity. The rod's damping is the file's:
// Rayleigh alpha on the node velocities relative to the chord AB, beta on
// the deformation rates.
std::string compressor_xml() {
  return "<robot name='compressor'><gravity g='9.80665'/><link name='world'/><link name='crank'><inertial><mass "
         "value='1'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0.02'/></inertial></link><joint "
         "name='crank_drive' type='continuous'><parent link='world'/><child link='crank'/><axis xyz='0 0 1'/><drive "
         "speed='100' stall_torque='20' free_speed='110'/></joint>" +
         seed_rod("rayleigh_alpha='0.002' rayleigh_beta='0.002'") +
         "<link name='slider'><inertial><mass value='0.5'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' "
         "izz='0'/></inertial></link><joint name='slider_guide' type='prismatic'><parent link='world'/><child "
         "link='slider'/><origin xyz='0.3048 0 0'/><axis xyz='1 0 0'/><limit lower='-1' upper='1' effort='0' "
         "velocity='0'/><dynamics friction='0' friction_coefficient='0.05' friction_speed='0.01'/><effort_table "
         "by='angle' angle_deg='0 30 60 180 270 330' effort='-600 -100 0 0 -100 -400'/></joint><loop_joint "
         "name='slider_end' type='pin' link1='slider' point1='0 0' link2='rod' point2='0.254 0'/></robot>";
}

// The channels the compressor's two runs share: mechanism's, corotational's.
const std::vector<std::pair<std::string, std::string>> kCompressorChannels = {{"u_crank_drive", "omega_rad_s"},
                                                                              {"drive_force", "crank_torque_Nm"},
                                                                              {"defl_rod", "midspan_deflection_m"},
                                                                              {"stress_rod", "peak_stress_Pa"},
                                                                              {"Ry_slider_guide", "guide_normal_N"},
                                                                              {"Ry_slider_end", "R_By_N"},
                                                                              {"N_rod_1", "N_1"},
                                                                              {"M_a_rod_4", "M_a_4"}};

// Over the first turn's time from the same rigid start, with
// corotational's defaults, the same numbers to the integrations' error:
// two files, two systems (their joints' frames and the crank's mass
// differ), one mechanism (measured: speed 8.9e-10, torque 7.6e-9,
// deflection 3.1e-8, normal force 1.2e-7, axial force 6.9e-7 of each
// channel's largest; 1e-5 allowed).
TEST(MechanismCli, CompressorWrittenForMechanismIsTheCorotationalOne) {
  const std::string mech = temp_dir() + "/mechanism.csv", coro = temp_dir() + "/corotational.csv";
  const std::string turn = " --t-end 0.06283185307179587 --samples 100 --out ";
  ASSERT_EQ(run("mechanism " + write_model("compressor.urdf", compressor_xml()) + turn + mech).status, 0);
  ASSERT_EQ(run("corotational " + model("fung_chen_1997_compressor") + turn + coro).status, 0);
  expect_same_channels(mech, coro, kCompressorChannels, 101, 1e-5);
}

// The bundled compressor's steady state, periodic in the crank's angle,
// the same file read by both commands, sampled at the crank angles
// 2 pi j / 100 (corotational's CSV leaves out the turn's end). mechanism's
// periods reach its estimate of 1e-6 (of every channel's swing) in 27
// turns; corotational's estimate (of the rod's Fourier coefficients and
// the mean speed) after those 27 turns is below it too. The two last turns
// are the same numbers to rounding (measured: speed 2.8e-15, torque
// 1.9e-14, deflection 1.7e-12, peak stress 4.9e-11, reactions 2.1e-9,
// axial force 1.5e-8 of each channel's largest; kSameSystemChannels
// allowed), where two systems of different coordinates differ by the
// integrator's error (the compressor written for mechanism, above).
TEST(MechanismCli, CompressorsSteadyTurnIsTheCorotationalOne) {
  const std::string mech = temp_dir() + "/mechanism.csv", coro = temp_dir() + "/corotational.csv";
  const std::string file = model("fung_chen_1997_compressor");
  const Outcome o = run("mechanism " + file + " --steady --samples 100 --json --out " + mech);
  ASSERT_EQ(o.status, 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["run"]["periodic_in"], "angle");
  EXPECT_LE(j["run"]["steady"]["error_estimate"].get<double>(), 1e-6);
  const int periods = j["run"]["steady"]["periods"];
  const Outcome c =
      run("corotational " + file + " --periods " + std::to_string(periods) + " --samples 100 --json --out " + coro);
  ASSERT_EQ(c.status, 0) << c.err;
  const nlohmann::json k = nlohmann::json::parse(c.out);
  EXPECT_LE(k["steady"]["steady_error_estimate"].get<double>(), 1e-6);
  expect_rounding_apart(mech, coro, 100);
  // The flywheel's answer: the mean speed 2 pi / T and the speed's
  // fluctuation (max - min) / mean over the turn's samples.
  const double mean = k["mean_speed_rad_s"], fluctuation = k["speed_fluctuation"];
  EXPECT_NEAR(j["drive_speed"]["mean"].get<double>(), mean, 1e-12 * mean);
  EXPECT_NEAR(j["drive_speed"]["fluctuation"].get<double>(), fluctuation, 1e-10 * fluctuation);
  const auto a = columns(slurp(mech)), b = columns(slurp(coro));
  // The crank's angle at every sample, both ways.
  for (size_t i = 0; i < 100; ++i) EXPECT_NEAR(a.at("q_crank_drive")[i], b.at("theta_rad")[i], 1e-12) << i;
}

// A corotational state file carries a slider-crank file's run on under
// mechanism (its crank, node 0's pin, the slider and the rod's nodes
// mapped onto the planar names): from the same deformed state a tenth of a
// turn each, the same numbers to rounding (measured: speed 1.4e-16,
// torque 2e-15, axial force 8e-11, reactions 2.3e-10 of each channel's
// largest; kSameSystemChannels allowed); another mechanism, or the seed
// without the compressor's slider, is refused in one line.
TEST(MechanismCli, CorotationalStateFileStartsTheSliderCrank) {
  const std::string file = model("fung_chen_1997_compressor"), state = temp_dir() + "/corotational_state.csv";
  ASSERT_EQ(run("corotational " + file + " --t-end 0.004 --save-state " + state).status, 0);
  const std::string mech = temp_dir() + "/mechanism.csv", coro = temp_dir() + "/corotational.csv";
  const std::string tenth = " --start " + state + " --t-end 0.010283185307179587";
  const Outcome o = run("mechanism " + file + tenth + " --samples 10 --json --out " + mech);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(nlohmann::json::parse(o.out)["run"]["t_start_s"].get<double>(), 0.004);
  ASSERT_EQ(run("corotational " + file + tenth + " --samples 100 --out " + coro).status, 0);
  expect_rounding_apart(mech, coro, 11);
  const std::string never = temp_dir() + "/never.csv";
  const struct {
    std::string args, message;
  } cases[] = {
      {"mechanism " + model("four_bar_flexible") + " --start " + state + " --t-end 1",
       state + ": " + model("four_bar_flexible") + ": a corotational state needs the slider-crank's joint 'crank_pin'"},
      {"mechanism " + model("fung_chen_1997") + " --start " + state + " --t-end 1",
       state + ": start state: a slider, which " + model("fung_chen_1997") + " has not"},
  };
  for (const auto& k : cases) {
    const Outcome e = run(k.args + " --out " + never);
    EXPECT_EQ(e.status, 2) << k.args << ": " << e.err;
    EXPECT_EQ(count_lines(e.err), 1) << e.err;
    EXPECT_NE(e.err.find(k.message), std::string::npos) << e.err;
    EXPECT_FALSE(std::ifstream(never).good()) << k.args;
  }
}

// --steady: the rigid four-bar has no degree of freedom besides its drive,
// so its second turn is its steady state (the change between the turns is
// the integrator's error); a lightly damped pendulum is not steady after 3
// periods, a numerical failure (exit 3) with no output file, unless the 3
// periods are what was asked for (--periods).
TEST(MechanismCli, SteadyStateReportsItsLastPeriodAndEstimate) {
  const std::string csv = temp_dir() + "/steady.csv";
  const Outcome o = run("mechanism " + model("four_bar") + " --steady --samples 36 --json --out " + csv);
  ASSERT_EQ(o.status, 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["schema"], "flexcrank.mechanism/10");
  const nlohmann::json& st = j["run"]["steady"];
  EXPECT_EQ(st["periods"], 2);
  EXPECT_DOUBLE_EQ(st["period_s"].get<double>(), 2 * M_PI / 20);
  EXPECT_LE(st["error_estimate"].get<double>(), 1e-6);
  EXPECT_DOUBLE_EQ(j["run"]["t_end_s"].get<double>(), 4 * M_PI / 20);
  const std::string text = slurp(csv);
  EXPECT_EQ(count_lines(text), 1 + 37);  // the last turn, both ends
  EXPECT_EQ(std::stod(text.substr(text.find('\n') + 1)), 2 * M_PI / 20);
  const std::string pendulum = write_model("light.urdf", torqued_pendulum("<dynamics damping='0.01'/>"));
  const std::string never = temp_dir() + "/never_steady.csv";
  const Outcome f = run("mechanism " + pendulum + " --steady --max-periods 3 --out " + never);
  EXPECT_EQ(f.status, 3) << f.err;
  EXPECT_EQ(count_lines(f.err), 1) << f.err;
  EXPECT_NE(f.err.find("mechanism: steady state not reached in 3 periods (estimated error "), std::string::npos)
      << f.err;
  EXPECT_FALSE(std::ifstream(never).good());
  // Exactly 3 periods (--periods): the same integration, its estimate
  // reported (the JSON's tolerance null) and a warning that it is not yet
  // steady, exit 0 and the last period written.
  const std::string three = temp_dir() + "/three_periods.csv";
  const Outcome p = run("mechanism " + pendulum + " --steady --periods 3 --json --out " + three);
  ASSERT_EQ(p.status, 0) << p.err;
  const nlohmann::json k = nlohmann::json::parse(p.out);
  EXPECT_EQ(k["run"]["steady"]["periods"], 3);
  EXPECT_TRUE(k["run"]["steady"]["tolerance"].is_null());
  EXPECT_GT(k["run"]["steady"]["error_estimate"].get<double>(), 1e-6);
  EXPECT_EQ(count_lines(p.err), 1) << p.err;
  EXPECT_NE(p.err.find("warning: after 3 periods (--periods) the steady-state error estimate is "), std::string::npos)
      << p.err;
  EXPECT_NE(p.err.find("not yet the steady state"), std::string::npos) << p.err;
  EXPECT_TRUE(std::ifstream(three).good());
}

// An unbalanced crank (1 kg at 0.1 m) under a motor and gravity, with
// joint damping: periodic in its angle.
std::string motor_crank() {
  return write_model(
      "motor_crank.urdf",
      "<robot name='m'><link name='world'/><gravity g='9.81'/><link name='crank'><inertial><origin xyz='0.1 0 0'/>"
      "<mass value='1'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0.002'/></inertial></link>"
      "<joint name='drive' type='continuous'><parent link='world'/><child link='crank'/><axis xyz='0 0 1'/>"
      "<drive speed='30' stall_torque='2' free_speed='40'/><dynamics damping='0.01'/></joint></robot>");
}

// A pendulum without a drive or gravity, its pivot joint called `joint`.
std::string free_pendulum(const std::string& file, const std::string& joint) {
  return write_model(file,
                     "<robot name='p'><link name='world'/><link name='bob'><inertial><mass value='1'/>"
                     "<inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='1'/></inertial></link><joint name='" +
                         joint +
                         "' type='continuous'><parent link='world'/><child link='bob'/><axis xyz='0 0 1'/></joint>"
                         "</robot>");
}

// Under a motor the periods are the driving joint's turns, sampled equally
// in its angle (to 1e-12 rad of it; 1e-10 allowed), however long each turn
// takes; the JSON says so.
TEST(MechanismCli, MotorsPeriodsAreTurnsSampledInItsAngle) {
  const std::string crank = motor_crank();
  const std::string csv = temp_dir() + "/turns.csv";
  const Outcome o = run("mechanism " + crank + " --periods 2 --samples 8 --json --out " + csv);
  ASSERT_EQ(o.status, 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["schema"], "flexcrank.mechanism/10");
  EXPECT_EQ(j["run"]["periodic_in"], "angle");
  EXPECT_EQ(j["run"]["periods"], 2);
  const auto c = columns(slurp(csv));
  ASSERT_EQ(c.at("q_drive").size(), 9u);
  for (size_t i = 0; i < 9; ++i) EXPECT_NEAR(c.at("q_drive")[i], 4 * M_PI * i / 8.0, 1e-10) << i;
  EXPECT_DOUBLE_EQ(j["run"]["t_end_s"].get<double>(), c.at("t_s")[8]);
  // The weight's torque makes the second turn's quarters unequal in time:
  // it opposes the crank rising from 0 to 90 degrees (to the top, the
  // slowest quarter) and drives it falling from 180 to 270 (the fastest;
  // measured 0.0514 s and 0.0455 s).
  EXPECT_GT(c.at("t_s")[5] - c.at("t_s")[4], 1.1 * (c.at("t_s")[7] - c.at("t_s")[6]));
}

// --save-state leaves the state a run ended in and --start carries a run
// on from it: a motor's second turn from the first's state is sampled in
// its angle from there (to 1e-12 rad; 1e-10 allowed) and ends when the two
// turns run at once do (to the integrator's error: 1e-10 accuracy,
// ~1e-9 s allowed); a state that is not this mechanism's, or a file that
// cannot be read, is one line and exit 2, with no output file.
TEST(MechanismCli, StateFilesCarryARunOn) {
  const std::string crank = motor_crank();
  const std::string first = temp_dir() + "/first_turn.csv", csv = temp_dir() + "/second_turn.csv";
  const Outcome a = run("mechanism " + crank + " --periods 1 --samples 4 --save-state " + first);
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.out.find("wrote " + first), std::string::npos) << a.out;
  EXPECT_EQ(slurp(first).rfind("flexcrank-mechanism-state,1\n", 0), 0u);
  const Outcome b = run("mechanism " + crank + " --start " + first + " --periods 1 --samples 8 --json --out " + csv);
  ASSERT_EQ(b.status, 0) << b.err;
  const nlohmann::json j = nlohmann::json::parse(b.out);
  EXPECT_EQ(j["run"]["start"], first);
  const auto c = columns(slurp(csv));
  ASSERT_EQ(c.at("q_drive").size(), 9u);
  for (size_t i = 0; i < 9; ++i) EXPECT_NEAR(c.at("q_drive")[i], 2 * M_PI * (1 + i / 8.0), 1e-10) << i;
  EXPECT_DOUBLE_EQ(j["run"]["t_start_s"].get<double>(), c.at("t_s")[0]);
  const Outcome whole = run("mechanism " + crank + " --periods 2 --samples 8 --json");
  ASSERT_EQ(whole.status, 0) << whole.err;
  const double t_whole = nlohmann::json::parse(whole.out)["run"]["t_end_s"].get<double>();
  EXPECT_NEAR(j["run"]["t_end_s"].get<double>(), t_whole, 1e-9);
  // What does not fit, and a name the file cannot hold.
  const std::string flexible = temp_dir() + "/four_bar_flexible_state.csv";
  ASSERT_EQ(run("mechanism " + model("four_bar_flexible") + " --t-end 0.01 --save-state " + flexible).status, 0);
  const std::string comma = free_pendulum("comma.urdf", "pi,vot");
  const std::string never = temp_dir() + "/never.csv", none = temp_dir() + "/none.csv";
  const struct {
    std::string args, message;
  } cases[] = {
      {"mechanism " + crank + " --start " + none + " --t-end 1", "option --start: cannot read " + none},
      {"mechanism " + model("four_bar_flexible") + " --start " + flexible + " --t-end 0.005",
       "option --t-end: 0.005 s is not after the start state's t = 0.01 s (" + flexible + ")"},
      {"mechanism " + model("four_bar") + " --start " + flexible + " --t-end 1",
       flexible + ": start state: nodes of link 'coupler', which is not flexible"},
      {"mechanism " + model("four_bar_flexible") + " --elements 2 --start " + flexible + " --t-end 1",
       flexible + ": start state: flexible link 'coupler' has 9 nodes, its beam 5 nodes (2 3-node elements)"},
      {"mechanism " + crank + " --start " + flexible + " --t-end 1",
       flexible + ": start state: joint 'crank_drive' is not in " + crank},
      {"mechanism " + crank + " --periods 1 --save-state " + temp_dir(), "option --save-state"},
      {"mechanism " + comma + " --t-end 0.1 --save-state " + never,
       "option --save-state: joint 'pi,vot': a name with a comma, '#', a control character or a blank at an end "
       "cannot be written to a state file"},
  };
  for (const auto& k : cases) {
    const Outcome o = run(k.args + " --out " + never);
    EXPECT_EQ(o.status, 2) << k.args << ": " << o.err;
    EXPECT_EQ(count_lines(o.err), 1) << o.err;
    EXPECT_NE(o.err.find(k.message), std::string::npos) << o.err;
    EXPECT_FALSE(std::ifstream(never).good()) << k.args;
  }
}

// --integrator generalized-alpha: its settings and counts in the JSON (the
// accuracy null: it takes fixed steps), and the flexible four-bar's motion
// CPodes' to its h^2 error (at 400 steps a turn the rocker's range is off
// by ~1e-6 rad; 1e-5 allowed).
TEST(MechanismCli, GeneralizedAlphaReportsItsStepsAndJacobians) {
  const std::string args = "mechanism " + model("four_bar_flexible") + " --t-end 0.05 --samples 10 --json";
  const Outcome a = run(args + " --integrator generalized-alpha --steps 400 --rho-inf 0.5");
  const Outcome c = run(args);
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(c.status, 0) << c.err;
  const nlohmann::json ja = nlohmann::json::parse(a.out), jc = nlohmann::json::parse(c.out);
  const nlohmann::json& r = ja["run"];
  EXPECT_EQ(ja["schema"], "flexcrank.mechanism/10");
  EXPECT_EQ(r["integrator"], "generalized-alpha");
  EXPECT_TRUE(r["accuracy"].is_null());
  EXPECT_EQ(r["steps_per_period"], 400);
  EXPECT_EQ(r["rho_infinity"], 0.5);
  EXPECT_EQ(r["steps"], 10 * 7);  // ceil(400 x 0.005 s / 0.314 s) = 7 a sample
  EXPECT_GT(r["jacobians"].get<long>(), 0);
  EXPECT_EQ(r["halved_steps"], 0);
  EXPECT_EQ(jc["run"]["integrator"], "cpodes");
  EXPECT_GT(jc["run"]["jacobians"].get<long>(), 0);  // CPodes counts its Jacobians
  EXPECT_TRUE(jc["run"]["halved_steps"].is_null());
  for (const char* end : {"q_min", "q_max"}) {
    EXPECT_NEAR(ja["joints"][1][end].get<double>(), jc["joints"][1][end].get<double>(), 1e-5) << end;
  }
}

// A bob on a crank turning at 8 pi rad/s, hanging inward or outward from
// the crank's pin (planar_steady_test.cpp's pendulum: its inward orbit's
// multiplier is 1.6e3, its outward one's 0.61), under a weak gravity that
// keeps the inward orbit near the drawn pose.
std::string crank_pendulum(double bob_x) {
  return "<robot name='p'><link name='world'/><gravity g='0.001'/><link name='crank'><inertial><mass value='1'/>"
         "<inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0.01'/></inertial></link>"
         "<joint name='drive' type='continuous'><parent link='world'/><child link='crank'/><axis xyz='0 0 1'/>"
         "<drive speed='25.132741228718345'/></joint><link name='bob'><inertial><origin xyz='" +
         std::to_string(bob_x) +
         " 0 0'/><mass value='1'/><inertia ixx='0' ixy='0' ixz='0' iyy='0' iyz='0' izz='0'/></inertial></link>"
         "<joint name='pivot' type='continuous'><parent link='crank'/><child link='bob'/><origin xyz='0.2 0 0'/>"
         "<axis xyz='0 0 1'/><dynamics damping='0.065536'/></joint></robot>";
}

// --shooting: its corrections and multiplier reach the JSON and the text;
// an unstable steady state is an answer, stable false with a warning.
TEST(MechanismCli, ShootingReportsItsMultiplierAndAnUnstableSteadyState) {
  const std::string inward = write_model("inward.urdf", crank_pendulum(-0.128));
  const std::string outward = write_model("outward.urdf", crank_pendulum(0.128));
  const Outcome u = run("mechanism " + inward + " --steady --shooting --tolerance 1e-9 --samples 36 --json");
  const Outcome s = run("mechanism " + outward + " --steady --shooting --samples 36 --json");
  const Outcome t = run("mechanism " + outward + " --steady --shooting --samples 36");
  // The weak gravity's swing is small: the periods' changes reach CPodes'
  // floor at ~3e-6 of it.
  const Outcome p = run("mechanism " + outward + " --steady --tolerance 1e-4 --samples 36 --json");
  for (const Outcome* o : {&u, &s, &t, &p}) ASSERT_EQ(o->status, 0) << o->err;
  const nlohmann::json ju = nlohmann::json::parse(u.out)["run"]["steady"];
  const nlohmann::json js = nlohmann::json::parse(s.out)["run"]["steady"];
  const nlohmann::json jp = nlohmann::json::parse(p.out)["run"]["steady"];
  EXPECT_EQ(ju["method"], "shooting");
  EXPECT_GT(ju["newton_iterations"].get<int>(), 0);
  EXPECT_EQ(ju["polished"], false);
  EXPECT_GT(ju["monodromy_multiplier"].get<double>(), 1000);  // 1.6e3 (planar_steady_test.cpp)
  EXPECT_EQ(ju["converged_monodromies"], 0);                  // CPodes: no smooth steps to fail
  EXPECT_EQ(ju["stable"], false);
  EXPECT_NE(u.err.find("warning: the steady state is unstable (monodromy multiplier"), std::string::npos) << u.err;
  EXPECT_EQ(count_lines(u.err), 1);
  // exp(-1/2) to 1e-3 (measured 1.3e-4 here, near the orbit's tiny swing:
  // CPodes' error at 1e-10 on perturbations of 1e-6 rad).
  EXPECT_NEAR(js["monodromy_multiplier"].get<double>(), std::exp(-0.5), 1e-3);
  EXPECT_EQ(js["stable"], true);
  EXPECT_TRUE(s.err.empty()) << s.err;
  EXPECT_NE(t.out.find("to the steady state by shooting, "), std::string::npos) << t.out;
  EXPECT_EQ(jp["method"], "periods");
  EXPECT_TRUE(jp["newton_iterations"].is_null());
  EXPECT_TRUE(jp["monodromy_multiplier"].is_null());
  EXPECT_TRUE(jp["converged_monodromies"].is_null());
  EXPECT_EQ(jp["stable"], true);
}

TEST(MechanismCli, BadInputIsOneLineAndExitTwo) {
  const std::string open = write_model("open.urdf", four_bar_xml(0.1, 0.35, 0.3, 0.4, 2));
  const std::string free = free_pendulum("pendulum.urdf", "pivot");
  std::string seed = slurp(model("fung_chen_1997"));
  seed.replace(seed.find("boundary=\"slider\""), 17, "boundary=\"pinned\"");
  const std::string pinned = write_model("pinned.urdf", seed);
  const std::string motor_by_time =
      write_model("motor_by_time.urdf", torqued_pendulum("<drive speed='1' stall_torque='5' free_speed='10'/>"));
  const struct {
    std::string args, message;
  } cases[] = {
      {"mechanism " + open, "open.urdf: loop_joint 'close': the mechanism cannot be assembled, the loop stays open by"},
      {"mechanism " + model("four_bar") + " --periods 2 --t-end 1", "options --periods and --t-end conflict"},
      {"mechanism " + model("four_bar") + " --periods 0", "option --periods: expected an integer in 1..1000000"},
      {"mechanism " + model("four_bar") + " --samples x", "option --samples"},
      {"mechanism " + free,
       "pendulum.urdf: the mechanism has no drive and no effort table by time: give the run's length with --t-end"},
      {"mechanism " + model("four_bar") + " --elements 3",
       "option --elements: " + model("four_bar") + " has no flexible link, got '3'"},
      {"mechanism " + model("fung_chen_1997") + " --damping -1,2e-5",
       "option --damping (alpha): expected in [0, 1e9] 1/s, got -1"},
      {"mechanism " + model("fung_chen_1997") + " --element 5-node",
       "option --element: expected 2-node or 3-node, got 5-node"},
      {"mechanism " + model("fung_chen_1997") + " --gravity maybe", "option --gravity"},
      {"mechanism " + pinned,
       "pinned.urdf: a slider-crank file (its loop_joint is type slider_end): the corotational mechanism has the "
       "slider end only (got boundary pinned)"},
      {"mechanism " + model("four_bar") + " --steady --t-end 2",
       "options --steady and --t-end conflict: the steady state runs whole periods"},
      {"mechanism " + model("four_bar") + " --steady --periods 2 --tolerance 1e-3",
       "options --periods and --tolerance/--max-periods conflict: give a count or a tolerance"},
      {"mechanism " + model("four_bar") + " --steady --shooting --periods 2",
       "option --periods: not with --shooting (Newton runs to the tolerance), got 2"},
      {"mechanism " + model("four_bar") + " --tolerance 1e-6", "option --tolerance needs --steady"},
      {"mechanism " + model("four_bar") + " --shooting", "option --shooting needs --steady"},
      {"mechanism " + model("four_bar") + " --steady --max-periods 1",
       "option --max-periods: expected an integer in 2..1000000"},
      {"mechanism " + free + " --steady",
       "pendulum.urdf: no periodic steady state: the mechanism has no drive and no effort table by time"},
      {"mechanism " + motor_by_time + " --steady",
       "motor_by_time.urdf: no periodic steady state: the effort table on joint 'pivot' is by time, and the motor's "
       "turn takes no fixed time"},
      {"mechanism " + motor_by_time,
       "motor_by_time.urdf: the effort table on joint 'pivot' is by time, and the motor's turn takes no fixed time: "
       "give the run's length with --t-end"},
      {"mechanism " + model("four_bar") + " --steps 400",
       "option --steps: generalized-alpha's or radau's (--integrator generalized-alpha|radau), got 400"},
      {"mechanism " + model("four_bar") + " --integrator generalized-alpha --accuracy 1e-6",
       "option --accuracy: not with generalized-alpha (it takes fixed steps: --steps), got 1e-6"},
      {"mechanism " + model("four_bar") + " --integrator generalized-alpha --rho-inf 2",
       "option --rho-inf: expected a number in [0, 1], got 2"},
      {"mechanism " + model("four_bar") + " --integrator euler",
       "option --integrator: expected one of rk-merson, rk3, rk-feldberg, rk2, cpodes, verlet, semi-explicit-euler2, "
       "explicit-euler, generalized-alpha, radau, got 'euler'"},
  };
  for (const auto& c : cases) {
    const Outcome o = run(c.args);
    EXPECT_EQ(o.status, 2) << c.args << ": " << o.err;
    EXPECT_EQ(count_lines(o.err), 1) << o.err;
    EXPECT_NE(o.err.find(c.message), std::string::npos) << o.err;
  }
}

}  // namespace
}  // namespace flexcrank::testing
