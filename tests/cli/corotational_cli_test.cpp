// flexcrank corotational as a user drives it (and modes and workprecision,
// the other subcommands whose options are a subset): only the options it honours,
// exactly S rows per revolution at every speed, the steady state and its
// estimate in the JSON, answers outside the model flagged, caps and
// divergence as numerical failures, CPodes' warnings kept off the terminal.
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.h"

namespace flexcrank::testing {
namespace {

const std::string kModel = std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf";

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// The bundled model with one attribute of <flexible> added.
std::string model_with_flexible(const std::string& attribute) {
  std::string s = slurp(kModel);
  const size_t p = s.find("<flexible ");
  EXPECT_NE(p, std::string::npos);
  s.insert(p + 10, attribute + " ");
  const std::string path = temp_dir() + "/edited.urdf";
  std::ofstream(path) << s;
  return path;
}

TEST(CorotationalCli, HelpOffersOnlyTheOptionsItHonours) {
  const Outcome h = run("corotational --help");
  ASSERT_EQ(h.status, 0);
  for (const char* o : {"--bc", "--mass", "--modes", "--quasi-static"}) {
    EXPECT_EQ(h.out.find(std::string(o) + " "), std::string::npos) << o;
  }
  for (const char* o : {"--steady", "--tolerance", "--element", "--damping", "--shear"}) {
    EXPECT_NE(h.out.find(o), std::string::npos) << o;
  }
  // The prescribed-frame subcommands keep them; the rod at rest (modes)
  // has no speed, crank ratio or damping to take.
  const Outcome hb = run("hb --help");
  EXPECT_NE(hb.out.find("--mass"), std::string::npos);
  const Outcome modes = run("modes --help");
  for (const char* o : {"--omega", "--lambda", "--damping"}) {
    EXPECT_EQ(modes.out.find(o), std::string::npos) << o;
  }
  EXPECT_EQ(run("modes " + kModel + " --omega 5").status, 2);
  // workprecision varies the mass model and the reduction itself.
  const Outcome wp = run("workprecision --help");
  for (const char* o : {"--mass", "--modes", "--quasi-static"}) {
    EXPECT_EQ(wp.out.find(o), std::string::npos) << o;
  }
  // Given anyway: refused with the reason, one line, exit 2.
  const Outcome m = run("corotational " + kModel + " --mass consistent");
  EXPECT_EQ(m.status, 2);
  EXPECT_EQ(m.err,
            "flexcrank: option --mass: the corotational beam's masses come with its element (--element "
            "2-node|3-node), got consistent\n");
  EXPECT_EQ(run("corotational " + kModel + " --steady newton").err,
            "flexcrank: option --steady: expected revolutions or shooting, got newton\n");
  EXPECT_EQ(run("corotational " + kModel + " --steady shooting --periods 3").err,
            "flexcrank: option --periods: not with --steady shooting (Newton runs to the tolerance), got 3\n");
}

TEST(CorotationalCli, WritesExactlySRowsPerRevolutionAtEverySpeed) {
  // The old time grid wrote 199 to 201 rows; now S rows at theta = 2 pi
  // (k + j / S) for the prescribed crank at any speed.
  const std::string csv = temp_dir() + "/rev.csv";
  for (const char* w : {"77", "199", "1000"}) {
    const Outcome r =
        run("corotational " + kModel + " --element 2-node --periods 2 --samples 50 --omega " + w + " --out " + csv);
    ASSERT_EQ(r.status, 0) << w << r.err;
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);  // header
    int j = 0;
    while (std::getline(in, line)) {
      const double theta = std::stod(line.substr(line.find(',') + 1));
      EXPECT_NEAR(theta, 2 * M_PI * (1 + j / 50.0), 1e-12) << w << " row " << j;
      ++j;
    }
    EXPECT_EQ(j, 50) << w;
  }
}

TEST(CorotationalCli, ReportsTheSteadyStateAndItsEstimate) {
  // Default: revolutions until the estimate meets 1e-6; shooting finds the
  // same state (the peak stress to 1e-6 of it: both tolerances).
  double peak[2] = {0, 0};
  int k = 0;
  for (const char* method : {"revolutions", "shooting"}) {
    const Outcome r =
        run("corotational " + kModel + " --element 2-node --elements 2 --samples 32 --json --steady " + method);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err, "");
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["schema"], "flexcrank.corotational/5");
    EXPECT_EQ(j["steady"]["method"], method);
    EXPECT_EQ(j["steady"]["multiplier_source"], k == 0 ? "observed contraction" : "monodromy");
    EXPECT_LE(j["steady"]["steady_error_estimate"].get<double>(), 1e-6);
    EXPECT_EQ(j["steady"]["tolerance"], 1e-6);
    EXPECT_EQ(j["steady"]["samples_per_revolution"], 32);
    EXPECT_EQ(j["valid"], true);
    EXPECT_GT(j["peak_strain"].get<double>(), 1e-5);
    EXPECT_EQ(j["model"]["strain_limit"], 1e-2);
    EXPECT_GT(j["integrator"]["steps"].get<long>(), 0);
    // The counts per integrated revolution are the totals over the revolutions.
    const auto& in = j["integrator"];
    const double revolutions = j["revolutions"].get<double>();
    EXPECT_DOUBLE_EQ(in["per_revolution"]["steps"].get<double>() * revolutions, in["steps"].get<double>());
    EXPECT_DOUBLE_EQ(in["per_revolution"]["rejected_steps"].get<double>() * revolutions,
                     in["attempts"].get<double>() - in["steps"].get<double>());
    EXPECT_GT(in["corrector_iterations"].get<long>(), in["steps"].get<long>() / 2);  // CPodes' Newton iterations
    peak[k++] = j["peak_stress_Pa"];
  }
  EXPECT_NEAR(peak[1], peak[0], 1e-6 * peak[0]);
  // A count instead: the estimate reported, a warning when it is not met.
  const Outcome c = run("corotational " + kModel + " --element 2-node --damping 0,2e-5 --periods 3 --json");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(count_lines(c.err), 1);
  EXPECT_EQ(c.err.rfind("flexcrank: warning: after 3 revolutions (--periods) the steady-state error estimate is ", 0),
            0u)
      << c.err;
  EXPECT_GT(nlohmann::json::parse(c.out)["steady"]["steady_error_estimate"].get<double>(), 1e-6);
}

TEST(CorotationalCli, OffersGeneralizedAlphaWithItsOwnOptions) {
  // Fixed steps: 320 a revolution over 32 samples, 10 a sample; the JSON
  // says which integrator ran and counts its Jacobians. Light damping:
  // the seed's beta = 2e-3 s makes Newton contract slowly at this step.
  const Outcome r = run("corotational " + kModel +
                        " --element 2-node --elements 2 --samples 32 --periods 2 --json --damping 0,2e-5 --integrator "
                        "generalized-alpha --steps 320 --rho-inf 0.5");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto& in = j["integrator"];
  EXPECT_EQ(in["method"], "generalized-alpha");
  EXPECT_EQ(in["steps_per_revolution"], 320);
  EXPECT_EQ(in["rho_infinity"], 0.5);
  EXPECT_TRUE(in["accuracy"].is_null());
  EXPECT_EQ(in["steps"].get<long>(), 2 * 320 + in["halved_steps"].get<long>());
  EXPECT_GT(in["jacobians"].get<long>(), 0);
  EXPECT_GE(in["corrector_iterations"].get<long>(), 2 * in["attempts"].get<long>());  // two a step, and redone ones
  // CPodes' JSON counts its Jacobians too, but has no factorizations or
  // halved steps.
  const nlohmann::json c =
      nlohmann::json::parse(run("corotational " + kModel + " --element 2-node --elements 2 --periods 1 --json").out);
  EXPECT_EQ(c["integrator"]["method"], "cpodes");
  EXPECT_GT(c["integrator"]["jacobians"].get<long>(), 0);
  EXPECT_GT(c["integrator"]["per_revolution"]["jacobians"].get<double>(), 0);
  EXPECT_TRUE(c["integrator"]["factorizations"].is_null());
  EXPECT_TRUE(c["integrator"]["halved_steps"].is_null());
  // Each integrator refuses the other's options, one line, exit 2.
  const std::pair<const char*, const char*> refused[] = {
      {" --integrator generalized-alpha --accuracy 1e-6",
       "option --accuracy: not with generalized-alpha (it takes fixed steps: --steps), got 1e-6"},
      {" --steps 800",
       "option --steps: generalized-alpha's or radau's (--integrator generalized-alpha|radau), got 800"},
      {" --integrator ga", "option --integrator: expected cpodes, generalized-alpha or radau, got ga"},
      {" --integrator radau --accuracy 1e-6",
       "option --accuracy: not with radau (it takes fixed steps: --steps), got 1e-6"},
      {" --integrator radau --rho-inf 0.5",
       "option --rho-inf: generalized-alpha's (--integrator generalized-alpha), got 0.5"},
      {" --integrator generalized-alpha --rho-inf 1.5", "option --rho-inf: expected a number in [0, 1], got 1.5"},
      {" --integrator generalized-alpha --steps 8", "option --steps: expected an integer in 16..10000000, got 8"}};
  for (const auto& [args, message] : refused) {
    const Outcome b = run("corotational " + kModel + args);
    EXPECT_EQ(b.status, 2) << args;
    EXPECT_EQ(b.err, std::string("flexcrank: ") + message + "\n") << args;
  }
}

TEST(CorotationalCli, OffersRadauWithAMatrixPerStepOfTheRevolution) {
  // Radau IIA: its default 200 steps a revolution over the 200 samples,
  // one a sample; its Newton matrices made in the first revolution (one a
  // step) and kept for the second, so at most 200 plus any made again; no
  // spectral radius; three realizations an iteration, two iterations a
  // step.
  const Outcome r = run("corotational " + kModel +
                        " --element 2-node --elements 2 --periods 2 --json --damping 0,2e-5 --integrator radau");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto& in = j["integrator"];
  EXPECT_EQ(in["method"], "radau");
  EXPECT_EQ(in["steps_per_revolution"], 200);
  EXPECT_TRUE(in["rho_infinity"].is_null());
  EXPECT_TRUE(in["accuracy"].is_null());
  EXPECT_EQ(in["steps"].get<long>(), 2 * 200 + in["halved_steps"].get<long>());
  EXPECT_GE(in["jacobians"].get<long>(), 200);
  EXPECT_LT(in["jacobians"].get<long>(), 2 * 200);
  EXPECT_GE(in["corrector_iterations"].get<long>(), 2 * in["attempts"].get<long>());
  EXPECT_GE(in["realizations"].get<long>(), 3 * in["corrector_iterations"].get<long>());
  EXPECT_EQ(j["valid"], true);
}

TEST(CorotationalCli, RadauKeepsTheEnergyBalanceThroughATransient) {
  // Six revolutions from the rigid start of the lightly damped rod: its
  // vibration falls by ~0.7 a revolution, so a step's stages a revolution
  // before are far from this revolution's, and the steps keep the
  // extrapolation (a lead is taken only when it moved less than the
  // extrapolation missed). The energy balance then stays within the
  // model's check, 1e-6 of the gross work (measured 5.2e-8; 1.4e-4 when
  // every step started from its lead).
  const Outcome r = run("corotational " + kModel +
                        " --element 2-node --elements 2 --periods 6 --json --damping 0,2e-5 --integrator radau");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_LE(j["energy_balance_relative"].get<double>(), 1e-6);
  EXPECT_EQ(j["valid"], true);
}

TEST(CorotationalCli, FlagsAnswersOutsideTheModel) {
  // Peak strain above the model's strain_limit (default peak strain ~1.6e-4).
  const Outcome s = run("corotational " + model_with_flexible("strain_limit=\"1e-4\"") + " --element 2-node --json");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_EQ(count_lines(s.err), 1);
  EXPECT_EQ(s.err.rfind("flexcrank: warning: outside the model: peak strain ", 0), 0u) << s.err;
  const nlohmann::json j = nlohmann::json::parse(s.out);
  EXPECT_EQ(j["valid"], false);
  EXPECT_NE(j["outside_model"].get<std::string>().find("strain_limit 0.0001"), std::string::npos);
  // The energy balance off by more than 1e-6 of the gross work: a coarse
  // integration (accuracy 1e-4 leaves ~3e-4).
  const Outcome e = run("corotational " + kModel + " --element 2-node --accuracy 1e-4 --tolerance 1e-3 --json");
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_EQ(count_lines(e.err), 1);
  EXPECT_NE(e.err.find("energy balance off by "), std::string::npos) << e.err;
  EXPECT_EQ(nlohmann::json::parse(e.out)["valid"], false);
  // A bad strain_limit is refused like any attribute.
  const Outcome b = run("corotational " + model_with_flexible("strain_limit=\"2\"") + " --element 2-node");
  EXPECT_EQ(b.status, 2);
  EXPECT_NE(b.err.find("strain_limit: expected in (0, 1], got 2"), std::string::npos) << b.err;
}

// The slider-crank runs as a planar mechanism, whose piston loads act on
// the slider's guide: a gas table on a massless slider is refused, naming
// the file and the element, one line, exit 2, no output file.
TEST(CorotationalCli, RefusesAPistonLoadOnAMasslessSlider) {
  std::string s = slurp(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997_compressor.urdf");
  const std::string mass = "<mass value=\"0.5\"/>";
  const size_t p = s.find(mass, s.find("<link name=\"slider\">"));
  ASSERT_NE(p, std::string::npos);
  s.replace(p, mass.size(), "<mass value=\"0\"/>");
  const std::string path = temp_dir() + "/massless_piston.urdf", out = temp_dir() + "/massless_piston.csv";
  std::ofstream(path) << s;
  const Outcome o = run("corotational " + path + " --periods 1 --out " + out);
  EXPECT_EQ(o.status, 2);
  EXPECT_EQ(o.err, "flexcrank: " + path +
                       ": <piston_load> on a massless slider: as a planar mechanism its gas force and friction act on "
                       "the slider's guide, which needs the slider's mass\n");
  EXPECT_FALSE(std::ifstream(out).good());
}

TEST(CorotationalCli, CapsAndDivergenceAreNumericalFailures) {
  // Stopped by its cap before the tolerance: exit 3, one line, no output file.
  const std::string csv = temp_dir() + "/never.csv";
  const Outcome cap = run("corotational " + kModel + " --element 2-node --max-periods 2 --tolerance 1e-9 --out " + csv);
  EXPECT_EQ(cap.status, 3);
  EXPECT_EQ(count_lines(cap.err), 1);
  // Two revolutions give one change and no contraction: the estimate is
  // unknown, said in words, not printed as inf.
  EXPECT_EQ(cap.err.rfind("flexcrank: numerical failure: corotational: steady state not reached in 2 revolutions "
                          "(estimated error unknown: it needs two changes, change ",
                          0),
            0u)
      << cap.err;
  EXPECT_FALSE(std::ifstream(csv).good());
  // Far beyond the rod's critical speed the rod folds: diverged, not numbers.
  const Outcome d = run("corotational " + kModel + " --element 2-node --omega 1e5");
  EXPECT_EQ(d.status, 3);
  EXPECT_EQ(count_lines(d.err), 1);
  EXPECT_NE(d.err.find("the motion diverged"), std::string::npos) << d.err;
  EXPECT_EQ(d.out, "");
  // CPodes' own warnings stay off the terminal: one line (simulate too).
  const Outcome s = run("simulate " + kModel + " --omega 1e6");
  EXPECT_EQ(s.status, 3);
  EXPECT_EQ(count_lines(s.err), 1) << s.err;
  EXPECT_EQ(s.err.find("CPODES"), std::string::npos) << s.err;
}

}  // namespace
}  // namespace flexcrank::testing
