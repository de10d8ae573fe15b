// The flexcrank executable: output formats, exit statuses, one-line errors,
// no partial output.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/model/model_loader.h"
#include "support/resonance.h"

namespace {

const std::string kModel = std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf";
const std::string kLight = std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997_light.urdf";

using flexcrank::testing::Outcome;
using flexcrank::testing::run;
using flexcrank::testing::slurp;
using flexcrank::testing::temp_dir;

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

TEST(Cli, HbJsonHasEveryDocumentedKey) {
  const Outcome r = run("hb " + kModel + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key : {"schema", "model", "dofs", "coefficients", "amplitude", "derived", "floquet_max_multiplier",
                          "floquet_exponent", "stable"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["dofs"].size(), 12u);
  EXPECT_EQ(j["dofs"][0], "psi_1");
  EXPECT_EQ(j["dofs"][1], "u_2");
  EXPECT_EQ(j["dofs"][11], "psi_5");
  EXPECT_EQ(j["model"]["harmonics"], 12);
  const auto& rows = j["coefficients"]["rows"];
  EXPECT_EQ(rows.size(), 25u);
  EXPECT_EQ(rows[1], "a1");
  EXPECT_EQ(rows[2], "b1");
  // A_p = sum_k sqrt(a_k^2 + b_k^2), c0 excluded.
  const auto& v = j["coefficients"]["values"];
  double A = 0;
  for (int k = 1; k <= 12; ++k) A += std::hypot(v[2 * k - 1][2].get<double>(), v[2 * k][2].get<double>());
  EXPECT_DOUBLE_EQ(j["amplitude"]["v_2"].get<double>(), A);
  EXPECT_TRUE(j["stable"].get<bool>());
  EXPECT_EQ(j["schema"], "flexcrank.hb/3");
  EXPECT_EQ(j["derived"]["dofs"], (std::vector<std::string>{"v_5", "D_B", "D_B_total"}));
  // The slider condition lets B move along the axis: D_B is not zero.
  EXPECT_GT(j["derived"]["amplitude"]["D_B"].get<double>(), 1e-9);
  // The bent rod's end shortening is larger than its axial stretch here
  // (docs/model.md: f about three times the stretch at 100 rad/s), so the
  // second-order displacement is several times the linear part; the slopes
  // are small (v_3 7.3e-4 m on a 0.254 m rod: ~1e-2 rad), well inside the
  // expansion's range, so no warning.
  EXPECT_GT(j["derived"]["amplitude"]["D_B_total"].get<double>(), 3 * j["derived"]["amplitude"]["D_B"].get<double>());
  const double slope = j["derived"]["max_slope_rad"].get<double>();
  EXPECT_GT(slope, 1e-3);
  EXPECT_LT(slope, 3e-2);
}

TEST(Cli, SteepRodIsWarnedAboutOnceAndStillAnswers) {
  // The lightly damped rod at its first bending resonance: amplitudes far
  // outside the linear theory, slope above 0.1 rad. A valid answer with one
  // warning line naming the slope and the speed.
  const Outcome r = run("hb " + kLight + " --omega 724 --stability off --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(lines(r.err), 1);
  EXPECT_NE(r.err.find("flexcrank: warning: the rod's slope reaches "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" rad at Omega = 724 rad/s: above 0.1 rad"), std::string::npos) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["derived"]["max_slope_rad"].get<double>(), 0.1);
}

TEST(Cli, PinnedEndDoesNotMoveAlongTheAxis) {
  const Outcome r = run("hb " + kModel + " --bc pinned --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["derived"]["amplitude"]["D_B"].get<double>(), 0.0);
  EXPECT_EQ(j["derived"]["amplitude"]["D_B_total"].get<double>(), 0.0);
  EXPECT_GT(j["derived"]["max_slope_rad"].get<double>(), 1e-3);  // the rod still bends
  EXPECT_EQ(j["dofs"].size(), 11u);
}

TEST(Cli, ModesAscending) {
  const Outcome r = run("modes " + kModel + " --json --elements 8");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto& f = j["frequencies_rad_s"];
  ASSERT_EQ(f.size(), 24u);
  for (size_t i = 1; i < f.size(); ++i) EXPECT_GE(f[i].get<double>(), f[i - 1].get<double>());
}

TEST(Cli, ShearOffIsTheStifferEulerBernoulliBeam) {
  // --shear off: the model says so, and every bending frequency rises (the
  // shear-rigid beam is stiffer; the first by ~2e-4, tests/fe/modes_test).
  const Outcome on = run("modes " + kModel + " --json");
  const Outcome off = run("modes " + kModel + " --json --shear off");
  ASSERT_EQ(on.status, 0) << on.err;
  ASSERT_EQ(off.status, 0) << off.err;
  const nlohmann::json a = nlohmann::json::parse(on.out), b = nlohmann::json::parse(off.out);
  EXPECT_EQ(a["model"]["shear_deformation"], true);
  EXPECT_EQ(b["model"]["shear_deformation"], false);
  const double w_on = a["frequencies_rad_s"][0], w_off = b["frequencies_rad_s"][0];
  EXPECT_GT(w_off / w_on - 1, 1e-4);
  EXPECT_LT(w_off / w_on - 1, 1e-2);
  EXPECT_EQ(run("modes " + kModel + " --shear maybe").err,
            "flexcrank: option --shear: expected on or off, got 'maybe'\n");
}

TEST(Cli, HbWithQuasiStaticShapes) {
  // --quasi-static W on a reduced model: reported in the model, and the
  // answer within 1e-8 of the same reduced model's (tests/hb: 3e-10 on 16
  // elements) while it is not the same computation (the text says so).
  const Outcome a = run("hb " + kModel + " --json --elements 16 --modes 1");
  const Outcome b = run("hb " + kModel + " --json --elements 16 --modes 1 --quasi-static 2.5e4");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  const nlohmann::json ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(jb["model"]["quasi_static_above_rad_s"], 25000.0);
  EXPECT_EQ(ja["model"]["quasi_static_above_rad_s"], 0.0);
  const double pa = ja["amplitude"]["psi_1"].get<double>(), pb = jb["amplitude"]["psi_1"].get<double>();
  EXPECT_NEAR(pb, pa, 1e-8 * pa);
  const Outcome t = run("hb " + kModel + " --elements 16 --modes 1 --quasi-static 2.5e4");
  EXPECT_NE(t.out.find("1 modes (8 coordinates), 3 quasi-static"), std::string::npos) << t.out;
}

TEST(Cli, UnstableSteadyStateIsPrintedWithAWarning) {
  const Outcome r = run("hb " + kLight + " --geometric-stiffness on --omega 1000 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(nlohmann::json::parse(r.out)["stable"].get<bool>());
  // Dynamic buckling: the deflection grows past the small-slope range too,
  // which the second line says.
  EXPECT_EQ(lines(r.err), 2);
  EXPECT_EQ(r.err.rfind("flexcrank: warning: the periodic steady state at Omega = 1000 rad/s is unstable", 0), 0u)
      << r.err;
  EXPECT_NE(r.err.find("\nflexcrank: warning: the rod's slope reaches "), std::string::npos) << r.err;
}

// The undamped pinned model's resonance near 724 rad/s (linear, H = 4), as
// option text at full precision.
std::string resonance() {
  flexcrank::model::MechanismSpec s = flexcrank::model::load_model(kModel);
  s.rayleigh_alpha = s.rayleigh_beta = 0;
  s.bc = flexcrank::fe::BoundaryCondition::pinned;
  const flexcrank::mechanism::PeriodicModel m = flexcrank::model::make_periodic_model(s);
  const flexcrank::hb::HarmonicBalance hb(m, flexcrank::mechanism::Kinematics::linear, 4);
  char w[64];
  std::snprintf(w, sizeof w, "%.17g", flexcrank::testing::find_resonance(hb, m.natural_frequencies()(0)));
  return w;
}

TEST(Cli, SingularSystemExitsWithStatus3AndNoNumbers) {
  const Outcome r = run("hb " + kModel +
                        " --damping 0,0 --bc pinned --kinematics linear --harmonics 4 --json --omega " + resonance());
  EXPECT_EQ(r.status, 3);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(lines(r.err), 1);
  EXPECT_EQ(r.err.rfind("flexcrank: numerical failure: harmonic-balance system is singular at Omega = 724.", 0), 0u)
      << r.err;
  // It states what was measured (the estimate and the threshold), never nan.
  EXPECT_NE(r.err.find("reciprocal condition estimate "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" below 1e-13 ("), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("nan"), std::string::npos) << r.err;
}

struct BadArgs {
  std::string args, message;
};

// Bad model files for the table below: name -> text.
std::string write_model(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string model_with(const std::string& from, const std::string& to) {
  std::string s = slurp(kModel);
  const size_t p = s.find(from);
  if (p == std::string::npos)
    ADD_FAILURE() << "bundled model lacks " << from;
  else
    s.replace(p, from.size(), to);
  return s;
}

TEST(Cli, BadInputsGetOneLineAndStatus2) {
  // One table of bad inputs through the executable: each gets its
  // exact one-line message on stderr, exit status 2, nothing on stdout and
  // no output file. Model-file cases are files written here; the loader's
  // own table (tests/model) covers more of them.
  const std::string M = kModel, dir = temp_dir();
  const std::string nested = [] {
    std::string x;
    for (int i = 0; i < 100; ++i) x += "<x>";
    for (int i = 0; i < 100; ++i) x += "</x>";
    return x;
  }();
  const std::string F = dir + "/";
  const std::string flex_line = ": line 25: <flexible>: ";
  struct File {
    const char* name;
    std::string text;
  };
  const File files[] = {
      {"not_xml.urdf", "this is not a model"},
      {"dtd.urdf",
       "<?xml version=\"1.0\"?>\n<!DOCTYPE robot [<!ENTITY big \"aaaa\">]>\n<robot name=\"x\">&big;</robot>\n"},
      {"nested.urdf", model_with("<link name=\"world\"/>", "<link name=\"world\"/>" + nested)},
      {"huge.urdf", model_with("density=\"7747.96\"", "density=\"" + std::string(200000, '7') + "\"")},
      {"latin1.urdf", model_with("Fung & Chen", "Fung \xe9 Chen")},
      {"e308.urdf", model_with("youngs_modulus=\"2.0684e11\"", "youngs_modulus=\"1e308\"")},
      {"e-308.urdf", model_with("area=\"1.6129e-4\"", "area=\"1e-308\"")},
      {"negdamp.urdf", model_with("rayleigh_alpha=\"0.002\"", "rayleigh_alpha=\"-0.002\"")},
      {"nan.urdf", model_with("density=\"7747.96\"", "density=\"NaN\"")},
      {"noE.urdf", model_with("youngs_modulus=\"2.0684e11\"", "")},
      {"bc.urdf", model_with("boundary=\"slider\"", "boundary=\"clamped\"")},
      {"r_ge_L.urdf", model_with("xyz=\"0.0508 0 0\"", "xyz=\"0.254 0 0\"")},
      {"dup.urdf",
       model_with("</robot>",
                  "<loop_joint name=\"b2\" type=\"slider_end\" link=\"rod\" slider=\"slider\"/>\n</robot>")},
  };
  for (const File& f : files) write_model(dir, f.name, f.text);
  const std::string out_file = F + "afile";
  std::ofstream(out_file) << "keep";
  const BadArgs cases[] = {
      // Options out of range or malformed.
      {"hb " + M + " --lambda 1.2", "flexcrank: option --lambda: expected lambda = r / L in (0, 0.95], got 1.2"},
      {"hb " + M + " --lambda 0", "flexcrank: option --lambda: expected lambda = r / L in (0, 0.95], got 0"},
      {"hb " + M + " --elements 0", "flexcrank: option --elements: expected an integer in 1..1000, got 0"},
      {"hb " + M + " --modes 12", "flexcrank: option --modes: expected an integer in 0..11 for 4 elements, got 12"},
      {"simulate " + M + " --modes -1",
       "flexcrank: option --modes: expected an integer in 0..11 for 4 elements, got -1"},
      {"corotational " + M + " --samples 5", "flexcrank: option --samples: expected an integer in 16..100000, got 5"},
      {"corotational " + M + " --modes 2",
       "flexcrank: option --modes: the corotational beam is not reduced (its node bodies carry every dof), got 2"},
      {"corotational " + M + " --modes 1 --quasi-static 3e4",
       "flexcrank: option --modes: the corotational beam is not reduced (its node bodies carry every dof), got 1"},
      {"corotational " + M + " --tolerance 0", "flexcrank: option --tolerance: expected a number in (0, 0.1], got 0"},
      {"corotational " + M + " --accuracy 1", "flexcrank: option --accuracy: expected a number in (0, 0.1], got 1"},
      {"corotational " + M + " --gravity maybe", "flexcrank: option --gravity: expected on or off, got 'maybe'"},
      {"corotational " + M + " --element quadratic",
       "flexcrank: option --element: expected 2-node or 3-node, got quadratic"},
      {"corotational " + M + " --mass lumped",
       "flexcrank: option --mass: the corotational beam's masses come with its element (--element 2-node|3-node), "
       "got lumped"},
      {"corotational " + M + " --periods 4 --tolerance 1e-6",
       "flexcrank: options --periods and --tolerance/--max-periods conflict: give a count or a tolerance"},
      {"hb " + M + " --modes two", "flexcrank: option --modes: expected an integer, got 'two'"},
      {"frobnicate " + M,
       "flexcrank: unknown subcommand 'frobnicate', expected one of: modes, hb, sweep, simulate, compare, stability, "
       "stability-merge, workprecision, linearization, corotational, mechanism (see flexcrank --help)"},
      {"",
       "flexcrank: a subcommand is required, one of: modes, hb, sweep, simulate, compare, stability, "
       "stability-merge, workprecision, linearization, corotational, mechanism (see flexcrank --help)"},
      {"hb " + M + " --quasi-static 3e4",
       "flexcrank: " + M +
           " (with options): quasi_static_above: needs modal reduction (modes > 0), got 30000 with modes 0"},
      {"simulate " + M + " --modes 1 --quasi-static -1",
       "flexcrank: option --quasi-static: expected 0 (none) or in (0, 1e9] rad/s, got -1"},
      {"hb " + M + " --modes 1 --quasi-static 3e4 --damping 0,0",
       "flexcrank: " + M +
           " (with options): quasi_static_above: needs Rayleigh damping (the shapes follow it), got "
           "30000 with rayleigh_alpha = rayleigh_beta = 0"},
      {"hb " + M + " --modes 1 --quasi-static 3e4 --target-error 1e-6",
       "flexcrank: option --target-error conflicts with --modes and --quasi-static: it chooses them"},
      {"simulate " + M + " --modes 1 --quasi-static 3e4 --target-error 1e-6",
       "flexcrank: option --target-error conflicts with --modes and --quasi-static: it chooses them"},
      {"hb " + M + " --elements four", "flexcrank: option --elements: expected an integer, got 'four'"},
      {"hb " + M + " --omega -5", "flexcrank: option --omega: expected in (0, 1e6] rad/s, got -5"},
      {"hb " + M + " --omega nan", "flexcrank: option --omega: expected a finite number, got 'nan'"},
      {"hb " + M + " --omega 1e308", "flexcrank: option --omega: expected in (0, 1e6] rad/s, got 1e+308"},
      {"hb " + M + " --damping 1", "flexcrank: option --damping: expected ALPHA,BETA, got '1'"},
      {"hb " + M + " --damping -1,0", "flexcrank: option --damping (alpha): expected in [0, 1e9] 1/s, got -1"},
      {"hb " + M + " --damping 1e300,0", "flexcrank: option --damping (alpha): expected in [0, 1e9] 1/s, got 1e+300"},
      {"hb " + M + " --damping 0,1e4", "flexcrank: option --damping (beta): expected in [0, 1e3] s, got 10000"},
      {"hb " + M + " --damping 0,inf", "flexcrank: option --damping: expected a finite number, got 'inf'"},
      {"hb " + M + " --bc clamped", "flexcrank: option --bc: expected slider or pinned, got 'clamped'"},
      {"hb " + M + " --mass diagonal", "flexcrank: option --mass: expected consistent or lumped, got 'diagonal'"},
      {"hb " + M + " --kinematics fast", "flexcrank: option --kinematics: expected exact or linear, got 'fast'"},
      {"hb " + M + " --harmonics 65", "flexcrank: option --harmonics: expected an integer in 1..64, got 65"},
      {"hb " + M + " --geometric-stiffness maybe",
       "flexcrank: option --geometric-stiffness: expected on or off, got 'maybe'"},
      {"hb " + M + " --elements 1000 --harmonics 64",
       "flexcrank: options --elements 1000 --harmonics 64: harmonic balance needs an estimated 11.9 GB (limit 4 GB; "
       "raise it with --max-memory-gb)"},
      {"hb " + M + " --max-memory-gb 0", "flexcrank: option --max-memory-gb: expected a number in (0, 1e6], got '0'"},
      {"simulate " + M + " --integrator leapfrog",
       "flexcrank: option --integrator: expected "
       "rk-merson|rk3|rk-feldberg|rk2|cpodes|verlet|semi-explicit-euler2|explicit-euler, got 'leapfrog'"},
      {"simulate " + M + " --steady shooting --periods 5",
       "flexcrank: options --periods and --steady shooting conflict: shooting chooses its own periods"},
      {"simulate " + M + " --accuracy 0", "flexcrank: option --accuracy: expected a number in (0, 0.1], got 0"},
      {"simulate " + M + " --periods 1", "flexcrank: option --periods: expected an integer in 2..1000000, got 1"},
      {"simulate " + M + " --out " + dir,
       "flexcrank: option --out: '" + dir + "' is a directory, expected a file path"},
      {"simulate " + M + " --animate " + dir,
       "flexcrank: option --animate: '" + dir + "' is a directory, expected a file path"},
      {"simulate " + M + " --exaggerate 100", "flexcrank: option --exaggerate: needs --animate FILE.svg"},
      {"sweep " + M + " --omega-min 100 --omega-max 50 --points 3 --out " + F + "s1",
       "flexcrank: option --omega-max: expected a value > --omega-min = 100, got 50"},
      {"sweep " + M + " --omega-min 10 --omega-max 50 --points 1 --out " + F + "s2",
       "flexcrank: option --points: expected an integer in 2..100000, got 1"},
      {"sweep " + M + " --omega-min 10 --omega-max 50 --points 3 --lambda 0.2,2 --out " + F + "s3",
       "flexcrank: option --lambda: expected lambda = r / L in (0, 0.95], got 2"},
      {"sweep " + M + " --omega-min 10 --omega-max 50 --points 3 --bc slider,free --out " + F + "s4",
       "flexcrank: option --bc: expected slider or pinned, got 'free'"},
      // Conflicting options.
      {"simulate " + M + " --fixed-step 1e-6 --accuracy 1e-6",
       "flexcrank: options --fixed-step and --accuracy conflict: a fixed step has no error control"},
      {"simulate " + M + " --periods 5 --tolerance 1e-6",
       "flexcrank: options --periods and --tolerance conflict: give a period count or a tolerance"},
      {"sweep " + M + " --omega 100 --omega-min 10 --omega-max 50 --points 3 --out " + F + "s5",
       "flexcrank: option --omega conflicts with --omega-min/--omega-max: a sweep sets the crank speeds"},
      // Output locations.
      {"sweep " + M + " --omega-min 10 --omega-max 50 --points 3 --out " + out_file,
       "flexcrank: option --out: '" + out_file + "' exists and is not a directory"},
      {"sweep " + M + " --omega-min 10 --omega-max 50 --points 3 --out /proc/flexcrank_out",
       "flexcrank: option --out: cannot create '/proc/flexcrank_out': No such file or directory"},
      // Time refused up front, before any output directory exists.
      {"sweep " + M + " --elements 100 --omega-min 10 --omega-max 50 --points 2000 --out " + F + "s6",
       "flexcrank: options --elements 100 --points 2000 (1 curves): an estimated 1.4e+05 s of CPU (limit 86400 s; "
       "raise it with --max-cpu)"},
      {"stability " + M +
           " --elements 60 --omega-min 10 --omega-max 50 --points 1000 --lambda 0.2 --max-cpu 3600 "
           "--out " +
           F + "s7",
       "flexcrank: options --elements 60 --points 1000 --lambda (1 values): an estimated 1.2e+05 s of CPU (limit "
       "3600 s; raise it with --max-cpu)"},
      {"sweep " + M + " --omega-min 10 --omega-max 50 --points 3 --max-cpu 0 --out " + F + "s8",
       "flexcrank: option --max-cpu: expected a number in (0, 1e9], got '0'"},
      {"simulate " + M + " --integrator explicit-euler --fixed-step 1e-9",
       "flexcrank: options --fixed-step 1e-09: 1.3e+08 steps for 2 periods need at least an estimated 3.8e+03 s of "
       "CPU (limit --max-cpu 60 s)"},
      {"simulate " + M + " --elements 1000 --max-memory-gb 1",
       "flexcrank: option --elements 1000: the Simbody rod needs an estimated 1.7 GB (limit 1 GB; raise it with "
       "--max-memory-gb)"},
      // Unwritable even for root (CI runs as root: permission bits would not
      // stop it, sysfs refuses new files).
      {"sweep " + M + " --omega-min 10 --omega-max 50 --points 3 --out /sys",
       "flexcrank: option --out: directory '/sys' is not writable"},
      {"stability " + M + " --omega-min 10 --omega-max 50 --points 3 --lambda 0.2 --out /sys",
       "flexcrank: option --out: directory '/sys' is not writable"},
      // Model paths and files.
      {"hb /nonexistent.urdf", "flexcrank: /nonexistent.urdf: cannot open model file: No such file or directory"},
      {"hb " + std::string(FLEXCRANK_MODELS_DIR),
       "flexcrank: " + std::string(FLEXCRANK_MODELS_DIR) + ": is a directory, expected a model file"},
      {"hb " + F + "not_xml.urdf", "flexcrank: " + F + "not_xml.urdf: not XML: Error document empty. at line 0"},
      {"hb " + F + "dtd.urdf",
       "flexcrank: " + F + "dtd.urdf: DOCTYPE declarations are refused (no DTDs or entities in model files)"},
      {"hb " + F + "nested.urdf", "flexcrank: " + F + "nested.urdf: elements nested 101 deep (limit 64)"},
      {"hb " + F + "huge.urdf",
       "flexcrank: " + F + "huge.urdf" + flex_line +
           "density: expected a finite number, got '7777777777777777777777777777777777777777...(200000 bytes)'"},
      {"hb " + F + "latin1.urdf", "flexcrank: " + F + "latin1.urdf: not valid UTF-8 at byte offset 52"},
      {"hb " + F + "e308.urdf", "flexcrank: " + F + "e308.urdf" + flex_line +
                                    "youngs_modulus: expected a finite number in [1e-12, 1e15], got 1e+308"},
      {"hb " + F + "e-308.urdf",
       "flexcrank: " + F + "e-308.urdf" + flex_line + "area: expected a finite number in [1e-12, 1e15], got 1e-308"},
      {"hb " + F + "negdamp.urdf",
       "flexcrank: " + F + "negdamp.urdf" + flex_line + "rayleigh_alpha: expected in [0, 1e9] 1/s, got -0.002"},
      {"hb " + F + "nan.urdf",
       "flexcrank: " + F + "nan.urdf" + flex_line + "density: expected a finite number, got 'NaN'"},
      {"hb " + F + "noE.urdf",
       "flexcrank: " + F + "noE.urdf" + flex_line + "missing required attribute youngs_modulus"},
      {"hb " + F + "bc.urdf",
       "flexcrank: " + F + "bc.urdf: line 54: <loop_joint>: boundary: expected slider or pinned, got 'clamped'"},
      {"hb " + F + "r_ge_L.urdf",
       "flexcrank: " + F + "r_ge_L.urdf: crank/rod ratio: expected lambda = r / L in (0, 0.95], got 1"},
      {"hb " + F + "dup.urdf",
       "flexcrank: " + F + "dup.urdf: line 55: <loop_joint>: duplicated element <loop_joint> (first at line 54)"},
  };
  int count = 0;
  for (const BadArgs& c : cases) {
    const Outcome r = run(c.args);
    EXPECT_EQ(r.status, 2) << c.args;
    EXPECT_EQ(r.out, "") << c.args;
    EXPECT_EQ(r.err, c.message + "\n") << c.args;
    ++count;
  }
  EXPECT_GE(count, 40);
  // No sweep output directory was created by any refused sweep.
  for (const char* d : {"s1", "s2", "s3", "s4", "s5"}) EXPECT_FALSE(exists(F + d)) << d;
  EXPECT_EQ(slurp(out_file), "keep");
  // A crank speed inside the valid range (docs/model.md) whose period overflows: the
  // harmonic balance is fine (static limit), Floquet is a numerical failure.
  const Outcome tiny = run("hb " + M + " --omega 1e-308");
  EXPECT_EQ(tiny.status, 3);
  EXPECT_EQ(tiny.out, "");
  EXPECT_EQ(
      tiny.err,
      "flexcrank: numerical failure: Floquet analysis needs a finite period, got T = inf s (crank speed too small)\n");
  EXPECT_EQ(run("hb " + M + " --omega 1e-308 --stability off --json").status, 0);
  // Unknown options and missing arguments: CLI11's wording, still one line.
  for (const std::string& args : {"hb " + M + " --foo", std::string("hb"), "frobnicate " + M}) {
    const Outcome r = run(args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(lines(r.err), 1) << args << ": " << r.err;
  }
}

TEST(Cli, SimulateAgreesWithHbAndReportsItsCost) {
  for (const char* mass : {"consistent", "lumped"}) {
    const Outcome sim = run("simulate " + kModel + " --json --mass " + mass);
    ASSERT_EQ(sim.status, 0) << sim.err;
    const Outcome hb = run("hb " + kModel + " --json --mass " + mass);
    ASSERT_EQ(hb.status, 0) << hb.err;
    const nlohmann::json a = nlohmann::json::parse(sim.out), b = nlohmann::json::parse(hb.out);
    for (const char* key : {"schema", "model", "dofs", "coefficients", "amplitude", "derived", "stats", "cpu_s",
                            "periods", "steady_method", "steady_error_estimate"}) {
      EXPECT_TRUE(a.contains(key)) << key;
    }
    EXPECT_EQ(a["dofs"], b["dofs"]);
    EXPECT_EQ(a["steady_method"], "periods");
    EXPECT_GT(a["stats"]["steps_taken"].get<long>(), 0);
    // Integrator accuracy 1e-9: amplitudes agree to 1e-6 of the largest.
    double largest = 0;
    for (auto& [k, v] : b["amplitude"].items()) largest = std::max(largest, v.get<double>());
    for (auto& [k, v] : b["amplitude"].items()) {
      EXPECT_NEAR(a["amplitude"][k].get<double>(), v.get<double>(), 1e-6 * largest) << mass << " " << k;
    }
    // The derived outputs from Simbody's dofs: relative to their own size
    // (D_B_total is quadratic in the deflection: measured 1.5e-7).
    for (auto& [k, v] : b["derived"]["amplitude"].items()) {
      EXPECT_NEAR(a["derived"]["amplitude"][k].get<double>(), v.get<double>(), 1e-5 * v.get<double>())
          << mass << " " << k;
    }
  }
}

TEST(Cli, SimulateStopsExplicitIntegratorsOnTheStiffModelWithAMessage) {
  // rk-merson on the default (stiff) damping needs steps near 1e-8 s: the
  // CPU cap stops it with the time reached, exit 3, no numbers.
  const std::string csv = temp_dir() + "/traj.csv";
  const Outcome r = run("simulate " + kModel + " --integrator rk-merson --max-cpu 1 --json --out " + csv);
  EXPECT_EQ(r.status, 3);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(lines(r.err), 1);
  EXPECT_EQ(r.err.rfind("flexcrank: numerical failure: simulate: CPU limit of 1 s reached at t = ", 0), 0u) << r.err;
  EXPECT_FALSE(exists(csv));
}

TEST(Cli, SimulateWritesTheLastPeriod) {
  const std::string csv = temp_dir() + "/traj.csv";
  const Outcome r = run("simulate " + kModel + " --out " + csv);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string text = slurp(csv);
  EXPECT_EQ(text.rfind("t_s,psi_1,u_2,v_2,psi_2", 0), 0u);
  EXPECT_NE(text.find(",v_5,D_B_m,crank_torque_Nm,D_B_total_m\n"), std::string::npos);
  EXPECT_EQ(lines(text), 65);  // header + 64 samples
}

TEST(Cli, SimulateAnimatesTheRod) {
  // One polyline whose points run through the 64 samples and back to the
  // first (65 values), five nodes, the slider block.
  const std::string svg = temp_dir() + "/rod.svg";
  const Outcome r = run("simulate " + kModel + " --animate " + svg);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string text = slurp(svg);
  EXPECT_EQ(text.rfind("<svg", 0), 0u);
  const size_t poly = text.find("<polyline");
  ASSERT_NE(poly, std::string::npos);
  const size_t values = text.find("values=\"", poly), end = text.find('"', values + 8);
  const std::string v = text.substr(values + 8, end - values - 8);
  EXPECT_EQ(std::count(v.begin(), v.end(), ';'), 64);
  EXPECT_NE(text.find("<rect fill=\"#d62728\""), std::string::npos);
}

TEST(Cli, SimulateByShootingWithSliderMassAndGeometricStiffnessAgreesWithHb) {
  // A model file with a 0.5 kg slider and the geometric stiffness on, at
  // 300 rad/s: Simbody's shooting steady state against hb (integrator
  // accuracy 1e-9 -> 1e-6 of the largest amplitude), and the JSON says how
  // it was obtained.
  std::string text = slurp(kModel);
  auto replace = [&](const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace("<mass value=\"0\"/>", "<mass value=\"0.5\"/>");
  replace("geometric_stiffness=\"false\"", "geometric_stiffness=\"true\"");
  const std::string model = temp_dir() + "/heavy_slider.urdf";
  { std::ofstream(model) << text; }
  const Outcome sim = run("simulate " + model + " --omega 300 --steady shooting --json");
  ASSERT_EQ(sim.status, 0) << sim.err;
  const Outcome hb = run("hb " + model + " --omega 300 --json");
  ASSERT_EQ(hb.status, 0) << hb.err;
  const nlohmann::json a = nlohmann::json::parse(sim.out), b = nlohmann::json::parse(hb.out);
  EXPECT_EQ(a["steady_method"], "shooting");
  EXPECT_GE(a["newton_iterations"].get<int>(), 1);
  EXPECT_EQ(a["stable"], true);
  EXPECT_EQ(a["model"]["slider_mass_kg"], 0.5);
  EXPECT_GT(a["crank_torque"]["peak_abs_Nm"].get<double>(), 0);
  double largest = 0;
  for (auto& [k, v] : b["amplitude"].items()) largest = std::max(largest, v.get<double>());
  for (auto& [k, v] : b["amplitude"].items()) {
    EXPECT_NEAR(a["amplitude"][k].get<double>(), v.get<double>(), 1e-6 * largest) << k;
  }
}

TEST(Cli, WorkPrecisionChartsEveryMethod) {
  // Every method has its rows; harmonic balance converges spectrally in H
  // (below 1e-12 by H = 16); CPodes at accuracy 1e-10 is within 1e-7 of the
  // reference; the explicit integrators are stopped by the cap (0.2 s), not
  // waited for; the linear model's error floor is its linearisation error.
  const std::string dir = temp_dir() + "/wp";
  const Outcome r = run("workprecision " + kModel + " --max-cpu 0.2 --out " + dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string csv = slurp(dir + "/workprecision.csv");
  auto field = [&](const std::string& key, int column) {
    const size_t at = csv.find(key);
    EXPECT_NE(at, std::string::npos) << key;
    std::string line = csv.substr(at, csv.find('\n', at) - at);
    for (int c = 0; c < column; ++c) line = line.substr(line.find(',') + 1);
    return line.substr(0, line.find(','));
  };
  EXPECT_LT(std::stod(field("hb exact,H=16,", 3)), 1e-12);
  EXPECT_GT(std::stod(field("hb exact,H=1,", 3)), 1e-2);
  EXPECT_LT(std::stod(field("cpodes consistent,accuracy=1e-10,", 3)), 1e-7);
  EXPECT_LT(std::stod(field("cpodes node-body,accuracy=1e-10,", 3)), 1e-7);
  EXPECT_GT(std::stod(field("hb linear,H=16,", 3)), 0.05);
  EXPECT_EQ(field("explicit (capped),rk-merson,", 4).rfind("cpu-limit", 0), 0u);
  EXPECT_LT(std::stod(field("elements (psi_1),n=32,", 3)), std::stod(field("elements (psi_1),n=4,", 3)));
  // Modal reduction: converges in the modes (load statics: 2e-6 with 1
  // mode, 2e-9 with 4 on these 4 elements), and Simbody integrates the
  // reduced model to its reduction error.
  const double m1 = std::stod(field("hb modal,modes=1 ", 3)), m4 = std::stod(field("hb modal,modes=4 ", 3));
  EXPECT_LT(m4, 1e-8);
  EXPECT_GT(m1, 10 * m4);
  EXPECT_LT(std::stod(field("cpodes modal,accuracy=1e-10 ", 3)), 1e-7);
  EXPECT_EQ(field("explicit modal (capped),rk-merson ", 4).rfind("cpu-limit", 0), 0u);
  // Quasi-static shapes on the 1-mode model: the answer of the reduction
  // (2e-6 on 4 elements); the explicit runs are there, here under the cap.
  EXPECT_LT(std::stod(field("hb quasi-static,H=16 ", 3)), 1e-5);
  EXPECT_NE(csv.find("quasi-static rk3,accuracy=1e-4 "), std::string::npos);
  EXPECT_EQ(slurp(dir + "/workprecision.svg").rfind("<svg", 0), 0u);
  // The cheapest for 1e-8 is harmonic balance; whether the full model
  // (H = 10, ~1.2 ms) or the 4-mode one (~1.5 ms) is a matter of CPU-time
  // jitter on a loaded machine, so either passes.
  EXPECT_NE(r.out.find("for 1e-08: hb "), std::string::npos) << r.out;
}

TEST(Cli, LinearizationErrorShrinksLikeLambda) {
  // docs/model.md: the linear model's difference from exact shrinks like lambda.
  // error / lambda over the first (smallest) decade constant to 1%; large at
  // lambda 0.5 (measured 0.60, 0.933 lambda as lambda -> 0).
  const std::string dir = temp_dir() + "/lin";
  const Outcome r = run("linearization " + kModel + " --points 7 --out " + dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream csv(slurp(dir + "/linearization.csv"));
  std::string line;
  std::getline(csv, line);
  std::vector<std::vector<double>> v;
  while (std::getline(csv, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) row.push_back(std::stod(f));
    v.push_back(row);
  }
  ASSERT_EQ(v.size(), 7u);
  EXPECT_NEAR(v[0][3] / v[2][3], 1.0, 0.01);  // lambda 0.005 and 0.05
  EXPECT_GT(v[6][1], 0.3);
  EXPECT_NEAR(v[6][0], 0.5, 1e-12);
}

TEST(Cli, TargetErrorChoosesTheCheapestModelThatMeetsIt) {
  // hb --target-error TOL picks n and H; the pick's actual psi_1 error
  // against a converged answer (hb exact, n = 64, H = 24) must be below TOL,
  // and a looser target must pick a model no bigger.
  auto psi1_harmonics = [&](const std::string& extra) {
    const Outcome r = run("hb " + kModel + " --json --stability off " + extra);
    EXPECT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const auto& rows = j["coefficients"]["rows"];
    EXPECT_EQ(j["dofs"][0], "psi_1");  // values[row][dof], psi_1 first
    std::vector<double> a;
    for (size_t k = 1; k + 1 < rows.size(); k += 2) {
      const double s = j["coefficients"]["values"][k][0], c = j["coefficients"]["values"][k + 1][0];
      a.push_back(std::hypot(s, c));
    }
    return std::make_pair(a, j);
  };
  const auto [ref, ref_json] = psi1_harmonics("--elements 64 --harmonics 24");
  const double scale = *std::max_element(ref.begin(), ref.end());
  int previous_n = 1000;
  for (double tol : {1e-6, 1e-4, 1e-2}) {
    const auto [a, j] = psi1_harmonics("--target-error " + std::to_string(tol));
    const int n = j["target_error"]["elements"];
    double err = 0;
    for (size_t k = 0; k < ref.size(); ++k) err = std::max(err, std::abs((k < a.size() ? a[k] : 0.0) - ref[k]));
    std::printf("target %.0e: n = %d, H = %d, %d modes (%d coordinates), actual %.3g\n", tol, n,
                j["target_error"]["harmonics"].get<int>(), j["target_error"]["modes"].get<int>(),
                j["target_error"]["coordinates"].get<int>(), err / scale);
    EXPECT_LT(err / scale, tol) << tol;
    // From 4 elements on (12 dofs) the chosen model is reduced (1e-6: 9
    // coordinates instead of 48), and reported as such.
    if (n >= 4) {
      EXPECT_GT(j["target_error"]["modes"].get<int>(), 0) << tol;
      EXPECT_LT(j["target_error"]["coordinates"].get<int>(), 3 * n) << tol;
    }
    EXPECT_EQ(j["model"]["modes"], j["target_error"]["modes"]);
    EXPECT_LE(n, previous_n);
    previous_n = n;
  }
  EXPECT_EQ(run("hb " + kModel + " --target-error 1e-6 --elements 8 --modes 2").err,
            "flexcrank: option --target-error conflicts with --elements and --modes: it chooses them\n");

  // simulate --target-error: the model as hb chooses it, the time domain
  // within the other half; the Simbody answer's actual psi_1 error against
  // the same converged reference must be below the target.
  for (double tol : {1e-4, 1e-6}) {
    const Outcome r = run("simulate " + kModel + " --json --target-error " + std::to_string(tol));
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const auto& v = j["coefficients"]["values"];
    double err = 0;
    for (size_t k = 0; k < ref.size(); ++k) {
      const size_t row = 2 * k + 1;
      const double a = row + 1 < v.size() ? std::hypot(v[row][0].get<double>(), v[row + 1][0].get<double>()) : 0.0;
      err = std::max(err, std::abs(a - ref[k]));
    }
    std::printf("simulate target %.0e: n = %d, %d modes, %s, accuracy %.0e: actual %.3g, %.3g s\n", tol,
                j["target_error"]["elements"].get<int>(), j["target_error"]["modes"].get<int>(),
                j["representation"].get<std::string>().c_str(), j["accuracy"].get<double>(), err / scale,
                j["cpu_s"].get<double>());
    EXPECT_LT(err / scale, tol) << tol;
    EXPECT_EQ(j["model"]["modes"], j["target_error"]["modes"]);
  }
  EXPECT_EQ(run("simulate " + kModel + " --target-error 1e-6 --accuracy 1e-8").err,
            "flexcrank: option --target-error conflicts with --accuracy: it chooses them\n");
}

TEST(Cli, SweepTargetErrorChoosesOneModelForTheSweep) {
  // sweep --target-error: one model for all cases (the largest choice at
  // the lowest, middle and highest speed of each). Check at the highest
  // speed: the swept A_psi_1 = sum_k |X_k| against hb on a converged model
  // (n = 64, H = 24): each harmonic is within TOL of the largest, so A_p is
  // within H TOL max_k |X_k| <= H TOL A_p.
  const double tol = 1e-5;
  const std::string dir = temp_dir() + "/sweep";
  const Outcome r = run("sweep " + kModel + " --json --omega-min 50 --omega-max 2000 --points 5 --target-error " +
                        std::to_string(tol) + " --out " + dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const int H = j["target_error"]["harmonics"];
  EXPECT_GT(j["target_error"]["modes"].get<int>(), 0);
  EXPECT_EQ(j["model"]["elements"], j["target_error"]["elements"]);
  const std::string csv = slurp(dir + "/sweep_slider_lambda_0.2.csv");
  const std::string last = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  const double omega = std::stod(last), a = std::stod(last.substr(last.find(',') + 1));
  EXPECT_NEAR(omega, 2000, 1e-9);
  const Outcome ref = run("hb " + kModel + " --json --stability off --elements 64 --harmonics 24 --omega 2000");
  ASSERT_EQ(ref.status, 0) << ref.err;
  const double a_ref = nlohmann::json::parse(ref.out)["amplitude"]["psi_1"];
  std::printf("sweep target %.0e: A_psi_1 at 2000 rad/s %.10g vs %.10g: %.3g (bound %.3g)\n", tol, a, a_ref,
              std::abs(a / a_ref - 1), H * tol);
  EXPECT_LT(std::abs(a - a_ref), H * tol * a_ref);
}

TEST(Cli, CorotationalRunsTheCompressorToItsSteadySpeed) {
  // The motor-driven compressor (models/fung_chen_1997_compressor.urdf):
  // the mean speed settles where the motor's torque meets the load (below
  // the initial 100 rad/s), the flywheel leaves a fluctuation, the energy
  // ledger balances (1e-6 of the gross work at accuracy 1e-8), and the
  // last revolution is written as CSV.
  const std::string model = std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997_compressor.urdf";
  const std::string csv = temp_dir() + "/rev.csv";
  const std::string svg = temp_dir() + "/rev.svg";
  // The 2-node element: this test is about the drive and the outputs, the
  // element's accuracy has its own.
  const Outcome r = run("corotational " + model + " --element 2-node --json --out " + csv + " --chart " + svg);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["drive"], "motor");
  const double mean = j["mean_speed_rad_s"];
  EXPECT_GT(mean, 80);
  EXPECT_LT(mean, 100);
  // Motor torque at the mean speed ~ the mean crank torque (the flywheel's
  // speed varies, the torque law is linear: equal exactly on the mean).
  EXPECT_NEAR(j["crank_torque"]["mean_Nm"].get<double>(), 20 * (1 - mean / 110), 0.02);
  EXPECT_GT(j["speed_fluctuation"].get<double>(), 0.01);
  EXPECT_LT(j["energy_balance_residual_J"].get<double>(), 1e-6 * j["gross_work_J"].get<double>());
  EXPECT_GT(j["peak_stress_Pa"].get<double>(), 1e6);
  const std::string text = slurp(csv);
  EXPECT_EQ(text.rfind("t_s,theta_rad,omega_rad_s,crank_torque_Nm,R_Ax_N,R_Ay_N,R_Bx_N,R_By_N,guide_normal_N,"
                       "slider_x_m,midspan_deflection_m,",
                       0),
            0u);
  EXPECT_EQ(lines(text), 201);  // the header and exactly 200 samples
  EXPECT_EQ(slurp(svg).rfind("<svg", 0), 0u);
  // hb and simulate refuse what the prescribed-frame mechanism does not have.
  for (const char* cmd : {"hb", "simulate", "sweep"}) {
    const Outcome h = run(std::string(cmd) + " " + model + " --omega-min 10 --omega-max 20 --points 2 --out /tmp/x");
    EXPECT_EQ(h.status, 2) << cmd;
  }
  EXPECT_EQ(run("hb " + model).err, "flexcrank: " + model +
                                        ": its motor drive, <piston_load> or <gravity> are modelled by `flexcrank "
                                        "corotational` only (the prescribed-frame mechanism, solved here, has none)\n");
  EXPECT_EQ(run("corotational " + kModel + " --bc pinned").err,
            "flexcrank: " + kModel + ": the corotational mechanism has the slider end only (got boundary pinned)\n");
  EXPECT_EQ(run("corotational " + kModel + " --periods 0").err,
            "flexcrank: option --periods: expected an integer in 1..100000, got 0\n");
}

TEST(Cli, CorotationalSaysWhichElementRuns) {
  // The JSON names the element and where its masses sit (the model file's
  // mass_model belongs to the prescribed-frame models); the 3-node element
  // is the default. Both carry the same physics: their midspan swings agree
  // to the 2-node element's lumping error on 4 elements (-5%, docs/model.md),
  // not more.
  double swing[2] = {0, 0};
  int k = 0;
  for (const char* element : {"3-node", "2-node"}) {
    const Outcome r = run("corotational " + kModel + " --json --periods 2" +
                          (std::string(element) == "3-node" ? "" : " --element 2-node"));
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["schema"], "flexcrank.corotational/5");
    const bool three = std::string(element) == "3-node";
    const int n = j["model"]["elements"];
    EXPECT_EQ(j["model"]["element"], element);
    EXPECT_EQ(j["model"]["mass_model"], three ? "gauss-lobatto" : "lumped");
    EXPECT_EQ(j["model"]["geometric_stiffness"], true);
    EXPECT_EQ(j["model"]["node_bodies"], three ? 2 * n + 1 : n + 1);
    swing[k++] = j["midspan_deflection"]["swing_m"];
  }
  EXPECT_GT(swing[1], 0.9 * swing[0]);
  EXPECT_LT(swing[1], swing[0]);
}

TEST(Cli, CorotationalTransientFromAStateFile) {
  // --t-end: every sample to --out, the final state to --save-state; a run
  // split at 0.01 s through the state file ends where the whole run does,
  // to the integrator's accuracy (CPodes 1e-8 on positions of ~0.1 m:
  // 1e-9 m; measured 2.6e-11 m).
  const std::string d = temp_dir(), s1 = d + "/s1.csv", s2 = d + "/s2.csv", s3 = d + "/s3.csv", h = d + "/h.csv";
  const Outcome a = run("corotational " + kModel + " --t-end 0.01 --save-state " + s1 + " --out " + h);
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_EQ(lines(slurp(h)), 1 + 33);  // header, t = 0 .. 0.01 every T / 200 = 3.14e-4 s
  const Outcome b = run("corotational " + kModel + " --t-end 0.02 --json --start " + s1 + " --save-state " + s2);
  ASSERT_EQ(b.status, 0) << b.err;
  const nlohmann::json j = nlohmann::json::parse(b.out);
  EXPECT_EQ(j["transient"]["from"], s1);
  EXPECT_NEAR(j["transient"]["t_start_s"].get<double>(), 0.01, 1e-15);
  ASSERT_EQ(run("corotational " + kModel + " --t-end 0.02 --save-state " + s3).status, 0);
  auto node = [](const std::string& text, int i) {
    const size_t at = text.find("node," + std::to_string(i) + ",");
    std::istringstream row(text.substr(at, text.find('\n', at) - at));
    std::string cell;
    std::vector<double> v;
    while (std::getline(row, cell, ',')) {
      if (cell != "node") v.push_back(std::stod(cell));
    }
    return v;
  };
  const std::vector<double> p2 = node(slurp(s2), 4), p3 = node(slurp(s3), 4);
  EXPECT_NEAR(p2[1], p3[1], 1e-9);
  EXPECT_NEAR(p2[2], p3[2], 1e-9);
  // What a start file must be.
  EXPECT_EQ(run("corotational " + kModel + " --start " + s1).err,
            "flexcrank: option --start: needs --t-end (a transient)\n");
  EXPECT_EQ(run("corotational " + kModel + " --t-end 0.02 --start " + s1 + " --element 2-node").err,
            "flexcrank: " + s1 + ": start state: 9 nodes for a rod of 5 (2-node elements)\n");
  EXPECT_EQ(run("corotational " + kModel + " --t-end 0.02 --periods 3").status, 2);
}

TEST(Cli, CompareShowsTheThreeMethods) {
  const Outcome r = run("compare " + kModel + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto& m = j["methods"];
  // Simbody against hb exact: integrator accuracy (1e-9 -> 1e-6 relative).
  EXPECT_LT(std::abs(m["simulate"]["relative_to_hb_exact"]["v_3"].get<double>()), 1e-6);
  EXPECT_EQ(m["hb exact"]["relative_to_hb_exact"]["v_3"].get<double>(), 0.0);
  // The seed's linear model is off by O(lambda) at lambda = 0.2 (15%).
  EXPECT_GT(std::abs(m["hb linear"]["relative_to_hb_exact"]["v_3"].get<double>()), 0.05);
  // The derived outputs too, each column from its own dofs; D_B_total is
  // quadratic in the deflection (measured 1.5e-7 against 4e-8 for v_3).
  EXPECT_EQ(j["schema"], "flexcrank.compare/3");
  EXPECT_EQ(j["derived"], (std::vector<std::string>{"v_5", "D_B", "D_B_total"}));
  EXPECT_LT(std::abs(m["simulate"]["relative_to_hb_exact"]["D_B_total"].get<double>()), 1e-5);
  EXPECT_GT(std::abs(m["hb linear"]["relative_to_hb_exact"]["D_B_total"].get<double>()), 0.05);
}

TEST(Cli, StabilityMapShardsMergeToTheUnshardedResultExactly) {
  const std::string dir = temp_dir(), whole = dir + "/whole", parts = dir + "/parts";
  const std::string grid = " --omega-min 500 --omega-max 20000 --points 5 --lambda 0.2,0.5 ";
  ASSERT_EQ(run("stability " + kModel + grid + "--out " + whole).status, 0);
  for (int k = 1; k <= 3; ++k) {
    const Outcome r = run("stability " + kModel + grid + "--shard " + std::to_string(k) + "/3 --out " + parts);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  EXPECT_FALSE(exists(parts + "/stability.csv"));
  ASSERT_EQ(run("stability-merge " + parts + " --shards 3").status, 0);
  const std::string a = slurp(whole + "/stability.csv"), b = slurp(parts + "/stability.csv");
  EXPECT_EQ(a, b);
  EXPECT_EQ(slurp(whole + "/stability.svg"), slurp(parts + "/stability.svg"));
  EXPECT_EQ(lines(a), 1 + 8 * 2 * 5);  // header + variants x lambdas x speeds
  // Physics (docs/model.md): without geometric stiffness the exact model loses
  // stability at high speed (centrifugal softening); with it the thin rod
  // buckles dynamically above ~10^3 rad/s; at 500 rad/s all is stable.
  auto stable = [&](const std::string& variant, const std::string& lambda, const std::string& omega) {
    for (size_t p = a.find(variant); p != std::string::npos; p = a.find(variant, p + 1)) {
      const std::string line = a.substr(a.rfind('\n', p) + 1, a.find('\n', p) - a.rfind('\n', p) - 1);
      if (line.find("," + lambda + ",") != std::string::npos && line.find("," + omega) != std::string::npos) {
        return line.substr(line.rfind(',') + 1) == "true";
      }
    }
    ADD_FAILURE() << "no row " << variant << " " << lambda << " " << omega;
    return false;
  };
  EXPECT_TRUE(stable("slider,model,off", "0.20000000000000001", "500,"));
  EXPECT_FALSE(stable("slider,model,off", "0.20000000000000001", "20000,"));
  EXPECT_FALSE(stable("slider,light,on", "0.20000000000000001", "1257.4"));
  EXPECT_TRUE(stable("pinned,light,on", "0.20000000000000001", "500,"));
  // Bad shards.
  const Outcome bad = run("stability " + kModel + grid + "--shard 4/3 --out " + parts);
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err, "flexcrank: option --shard: expected K/N with 1 <= K <= N <= 100000, got '4/3'\n");
  const Outcome missing = run("stability-merge " + parts + " --shards 4");
  EXPECT_EQ(missing.status, 2);
  EXPECT_EQ(missing.err, "flexcrank: stability-merge: missing shard " + parts + "/stability.shard-1-of-4.csv\n");
}

TEST(Cli, SweepWritesCsvAndChartsAtomically) {
  const std::string dir = temp_dir() + "/sweep";
  const Outcome r =
      run("sweep " + kLight +
          " --omega-min 50 --omega-max 5000 --points 40 --lambda 0.05,0.2 --bc slider,pinned --out " + dir);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"sweep_slider_lambda_0.05.csv", "sweep_pinned_lambda_0.2.csv", "sweep_slider.svg",
                        "sweep_pinned.svg", "sweep_lambda_0.05.svg", "sweep_lambda_0.2.svg"}) {
    EXPECT_TRUE(exists(dir + "/" + f)) << f;
  }
  const std::string csv = slurp(dir + "/sweep_slider_lambda_0.2.csv");
  EXPECT_EQ(lines(csv), 41);
  EXPECT_EQ(csv.rfind("omega_rad_s,A_psi_1,A_u_2", 0), 0u);
  EXPECT_NE(csv.find(",A_psi_5,A_v_5,A_D_B,A_D_B_total,max_slope_rad,floquet_max_multiplier,stable\n"),
            std::string::npos);
  // No temporary files left behind.
  EXPECT_FALSE(exists(dir + "/sweep_slider.svg.tmp." + std::to_string(::getpid())));
}

TEST(Cli, FailedSweepWritesNothing) {
  const std::string dir = temp_dir();
  // A numerical failure (an undamped resonance as the first point) leaves
  // no output directory content at all.
  const std::string out = dir + "/out";
  const Outcome s =
      run("sweep " + kModel + " --damping 0,0 --bc pinned --kinematics linear --harmonics 4 --omega-min " +
          resonance() + " --omega-max 800 --points 3 --out " + out);
  EXPECT_EQ(s.status, 3) << s.err;
  EXPECT_EQ(lines(s.err), 1) << s.err;
  EXPECT_FALSE(exists(out + "/sweep_pinned_lambda_0.2.csv"));
  EXPECT_FALSE(exists(out + "/sweep_pinned.svg"));
}

}  // namespace
