// A planar mechanism's state file (model::MechanismState,
// PlanarMechanism::state_record and state_from): a cantilever released from
// a bent start vibrates at its first bending frequency (and with
// rayleigh_alpha decays at alpha / 2), a run split through
// the file ends where the whole run does, and what the file gets wrong is
// named with its line or by how much it is off.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/model/state_file.h"
#include "flexcrank/simbody/planar_mechanism.h"

namespace flexcrank::simbody {
namespace {

using model::MechanismState;

constexpr double kBeta1L = 1.8751040687119611;  // a cantilever's first root of cos cosh = -1

std::string bundled_text(const std::string& name) {
  std::ifstream file(std::string(FLEXCRANK_MODELS_DIR) + "/" + name + ".urdf");
  return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

PlanarMechanism four_bar() {
  return PlanarMechanism(model::parse_planar_mechanism(bundled_text("four_bar_flexible"), "four_bar_flexible.urdf"));
}

PlanarRun run_to(const PlanarMechanism& m, const SimTK::State& start, double t_end, int samples) {
  PlanarRunOptions o;
  o.t_end = t_end;
  o.samples = samples;
  return run_planar_mechanism(m, o, start);
}

// A slender cantilever (L / sqrt(I / A) = 894) welded to the world, without
// gravity, 4 three-node elements. rayleigh_beta damps its first mode by
// zeta_1 = beta omega_1 / 2 = 8e-5 (the damped frequency lower by
// zeta_1^2 / 2 = 3e-9) and the elements' high modes, which CPodes follows at
// tiny steps when they ring (beta 1e-6: 289,000 steps, 30 s; 1e-5: 35,000).
const char* kCantilever =
    "<robot name='c'><link name='world'/><link name='beam'><flexible length='0.4' elements='4' "
    "youngs_modulus='7e9' density='2500' area='1e-3' second_moment='2e-10' rayleigh_beta='1e-5'/></link>"
    "<joint name='clamp' type='fixed'><parent link='world'/><child link='beam'/></joint></robot>";

// Released from rest in its first Euler-Bernoulli mode shape (tip 1e-3 m,
// so the motion is linear to ~(1e-3 / L)^2 = 6e-6), the cantilever vibrates
// at omega_1 = (beta_1 L)^2 sqrt(E I / (rho A L^4)), beta_1 L =
// 1.8751040687. What separates the beam from it: shear and rotary inertia,
// a relative ~(beta_1 L)^2 (1 + E / (kappa G)) I / (2 A L^2) = 9e-6 lower,
// and the elements' error (4 three-node elements, converging like l^4:
// ~1e-6). Measured -1.5e-5; 1e-4 allowed.
// The cantilever's record bent into its first Euler-Bernoulli mode shape,
// tip `tip` [m], at rest.
MechanismState bent_start(const PlanarMechanism& m, double tip) {
  const double L = 0.4, bL = kBeta1L;
  const double sigma = (std::cosh(bL) + std::cos(bL)) / (std::sinh(bL) + std::sin(bL));
  auto shape = [&](double x) {
    const double b = bL * x / L;
    return std::cosh(b) - std::cos(b) - sigma * (std::sinh(b) - std::sin(b));
  };
  auto slope = [&](double x) {
    const double b = bL * x / L;
    return bL / L * (std::sinh(b) + std::sin(b) - sigma * (std::cosh(b) - std::cos(b)));
  };
  MechanismState start = m.state_record(m.assembled_state());
  const double a = tip / shape(L);
  const std::vector<double>& station = m.beams()[0]->layout().station;
  for (size_t i = 0; i < start.beams[0].nodes.size(); ++i) {
    start.beams[0].nodes[i].y += a * shape(station[i]);
    start.beams[0].nodes[i].angle += std::atan(a * slope(station[i]));
  }
  return start;
}

// omega_1 of the cantilever's Euler-Bernoulli beam.
double cantilever_w1() {
  const double L = 0.4, E = 7e9, rho = 2500, A = 1e-3, I = 2e-10;
  return kBeta1L * kBeta1L * std::sqrt(E * I / (rho * A * std::pow(L, 4)));
}

TEST(PlanarState, CantileverFromABentStartVibratesAtItsFirstFrequency) {
  const PlanarMechanism m(model::parse_planar_mechanism(kCantilever, "cantilever.urdf"));
  const MechanismState start = bent_start(m, 1e-3);
  ASSERT_EQ(start.beams.size(), 1u);
  const MechanismState read = model::parse_mechanism_state(model::format_mechanism_state(start), "start.csv");
  EXPECT_EQ(read.beams[0].nodes[8].y, start.beams[0].nodes[8].y);  // 17 digits: exact round trip
  const SimTK::State s0 = m.state_from(read);
  EXPECT_EQ(m.beams()[0]->node_state(s0, 8).position[1], start.beams[0].nodes[8].y);
  const double w1 = cantilever_w1(), T1 = 2 * M_PI / w1;
  PlanarRunOptions o;
  o.t_end = 6 * T1;
  o.samples = 1200;
  o.accuracy = 1e-8;
  const PlanarRun r = run_planar_mechanism(m, o, s0);
  // Upward zero crossings of the midspan deflection from the chord,
  // linearly interpolated (200 samples a period: the interpolation's error
  // is ~(pi / 200)^2 / 6 of a sample interval at each, ~1e-7 of a period).
  std::vector<double> up;
  for (Eigen::Index k = 1; k < r.t.size(); ++k) {
    const double d0 = r.deflection(k - 1, 0), d1 = r.deflection(k, 0);
    if (d0 < 0 && d1 >= 0) up.push_back(r.t(k - 1) + (r.t(k) - r.t(k - 1)) * d0 / (d0 - d1));
  }
  ASSERT_GE(up.size(), 5u);
  const double period = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
  std::printf("cantilever: %.8g rad/s against Euler-Bernoulli's %.8g (%.3g)\n", 2 * M_PI / period, w1,
              2 * M_PI / period / w1 - 1);
  EXPECT_NEAR(2 * M_PI / period / w1, 1, 1e-4);
  // The ledger balances to the integrator's accuracy (1e-8) of the strain
  // energy it started with.
  EXPECT_LT(r.energy_balance_residual, 1e-4 * (m.mechanical_energy(s0) - m.mechanical_energy(m.assembled_state())));
}

// With rayleigh_alpha the welded cantilever's nodes are damped by -alpha M v
// (its root frame is Ground's), so every mode decays at alpha / 2 besides
// beta's beta omega^2 / 2: released in its first mode it decays like
// exp(-(alpha + beta omega_1^2) t / 2) (M, K and the damping linear at a tip
// of 1e-3 m, to ~6e-6; the peaks interpolated by parabolas through three
// samples, ~1e-8). Measured -2.5e-6 on the fitted rate; 1e-4 allowed. The
// energy ledger balances, dissipation included, to 1e-6 of the gross work
// at accuracy 1e-10 (measured 4.6e-7; at 1e-8 the ledger's own error,
// 9e-6, is larger).
TEST(PlanarState, CantileversMassDampingDecaysAtHalfAlpha) {
  std::string xml = kCantilever;
  xml.replace(xml.find("rayleigh_beta="), 0, "rayleigh_alpha='1' ");
  const PlanarMechanism m(model::parse_planar_mechanism(xml, "cantilever.urdf"));
  EXPECT_EQ(m.beams()[0]->rayleigh_alpha(), 1);
  const SimTK::State s0 = m.state_from(bent_start(m, 1e-3));
  const double w1 = cantilever_w1(), T1 = 2 * M_PI / w1, rate = (1 + 1e-5 * w1 * w1) / 2;
  PlanarRunOptions o;
  o.t_end = 6 * T1;
  o.samples = 1200;
  o.accuracy = 1e-10;
  const PlanarRun r = run_planar_mechanism(m, o, s0);
  // Every extremum of the midspan deflection, by a parabola through the
  // largest sample and its neighbours: (time, log |value|).
  std::vector<double> t, log_peak;
  for (Eigen::Index k = 1; k + 1 < r.t.size(); ++k) {
    const double a = r.deflection(k - 1, 0), b = r.deflection(k, 0), c = r.deflection(k + 1, 0);
    if (std::abs(b) < std::abs(a) || std::abs(b) < std::abs(c) || a * b < 0 || b * c < 0) continue;
    const double h = r.t(k) - r.t(k - 1), x = (a - c) / (2 * (a - 2 * b + c));
    t.push_back(r.t(k) + x * h);
    log_peak.push_back(std::log(std::abs(b - (a - c) * x / 4)));
  }
  ASSERT_GE(t.size(), 10u);
  // The least-squares slope of log |peak| against time.
  const double n = static_cast<double>(t.size());
  double st = 0, sl = 0, stt = 0, stl = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    st += t[i];
    sl += log_peak[i];
    stt += t[i] * t[i];
    stl += t[i] * log_peak[i];
  }
  const double slope = (n * stl - st * sl) / (n * stt - st * st);
  std::printf("cantilever with alpha = 1: decay rate %.8g against %.8g (%.3g)\n", -slope, rate, -slope / rate - 1);
  EXPECT_NEAR(-slope / rate, 1, 1e-4);
  // Nearly all of the energy went into the beam's damping.
  const Eigen::Index last = r.t.size() - 1;
  EXPECT_NEAR(r.ledger(last, 4), r.energy(0) - r.energy(last), 1e-6 * r.gross_work);
  EXPECT_GT(r.ledger(last, 4), 0.8 * r.energy(0));
  EXPECT_LE(r.energy_balance_residual, 1e-6 * r.gross_work);
}

// The flexible four-bar to 0.1 s, and to 0.05 s, written to a state file,
// read and run on to 0.1 s: the restart changes only the integrator's
// history, so the two end within its error (accuracy 1e-10; measured 3e-11
// rad and 6e-8 rad/s of ~20).
TEST(PlanarState, RunSplitThroughTheFileEndsWhereTheWholeRunDoes) {
  const PlanarMechanism m = four_bar();
  const PlanarRun whole = run_to(m, m.assembled_state(), 0.1, 20);
  const PlanarRun first = run_to(m, m.assembled_state(), 0.05, 10);
  const std::string text = model::format_mechanism_state(m.state_record(first.final_state));
  const PlanarRun second = run_to(m, m.state_from(model::parse_mechanism_state(text, "half.csv")), 0.1, 10);
  EXPECT_DOUBLE_EQ(second.t(0), 0.05);
  EXPECT_DOUBLE_EQ(second.t(10), 0.1);
  const MechanismState a = m.state_record(whole.final_state), b = m.state_record(second.final_state);
  ASSERT_EQ(a.joints.size(), 3u);
  for (size_t j = 0; j < a.joints.size(); ++j) {
    EXPECT_NEAR(b.joints[j].q, a.joints[j].q, 1e-9) << a.joints[j].name;
    EXPECT_NEAR(b.joints[j].u, a.joints[j].u, 1e-6) << a.joints[j].name;
  }
  for (size_t i = 0; i < a.beams[0].nodes.size(); ++i) {
    EXPECT_NEAR(b.beams[0].nodes[i].x, a.beams[0].nodes[i].x, 1e-10) << i;
    EXPECT_NEAR(b.beams[0].nodes[i].y, a.beams[0].nodes[i].y, 1e-10) << i;
  }
  // The ledger counts from the start: the second half's work and the
  // first's add up to the whole run's.
  for (Eigen::Index k = 0; k < 5; ++k) {
    const double sum = first.ledger(10, k) + second.ledger(10, k);
    EXPECT_NEAR(sum, whole.ledger(20, k), 1e-7 * (std::abs(whole.ledger(20, k)) + 1e-3)) << k;
  }
}

std::string error_of(const PlanarMechanism& m, const std::string& text) {
  try {
    m.state_from(model::parse_mechanism_state(text, "s.csv"));
  } catch (const model::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PlanarState, FileErrorsNameTheLine) {
  const PlanarMechanism m = four_bar();
  const std::string head = "flexcrank-mechanism-state,1\nt,0\n";
  const std::pair<std::string, std::string> rows[] = {
      {"t,0\n", "s.csv: line 1: expected the header 'flexcrank-mechanism-state,1'"},
      {"flexcrank-mechanism-state,2\n", "s.csv: line 1: expected the header 'flexcrank-mechanism-state,1'"},
      {"flexcrank-mechanism-state,1\n", "s.csv: expected the header and a t record"},
      {head + "t,1\n", "s.csv: line 3: t given twice"},
      {head + "crank,0,1\n", "s.csv: line 3: unknown record 'crank' (expected t, joint, node)"},
      {head + "joint,a,1\n", "s.csv: line 3: joint takes 3 values, got 2"},
      {head + "joint,a,1,x\n", "s.csv: line 3: expected a finite number, got 'x'"},
      {head + "joint,a,1,inf\n", "s.csv: line 3: expected a finite number, got 'inf'"},
      {head + "joint,,1,2\n", "s.csv: line 3: expected a name, got ''"},
      {head + "joint,a,1,2\njoint,a,1,2\n", "s.csv: line 4: joint 'a' given twice"},
      {head + "node,c,1.5,0,0,0,0,0,0\n", "s.csv: line 3: bad node index 1.5"},
      {head + "node,c,0,0,0,0,0,0,0\nnode,c,0,0,0,0,0,0,0\n", "s.csv: line 4: node 0 of link 'c' given twice"},
      {head + "node,c,1,0,0,0,0,0,0\n", "s.csv: node 0 of link 'c' missing"},
      {head + "node,c,0,0,0,0,0,0,0\n", "s.csv: expected at least 2 nodes of link 'c'"},
  };
  for (const auto& [text, message] : rows) EXPECT_EQ(error_of(m, text), message) << text;
}

// What a record gets wrong about the mechanism, from a correct one.
TEST(PlanarState, StatesThatDoNotFitAreRefusedByHowMuch) {
  ASSERT_EQ(four_bar().spec().size, 0.4);
  const PlanarMechanism m = four_bar();
  const MechanismState good = m.state_record(m.assembled_state());
  EXPECT_EQ(error_of(m, model::format_mechanism_state(good)), "no error");
  auto with = [&](auto change) {
    MechanismState s = good;
    change(s);
    return error_of(m, model::format_mechanism_state(s));
  };
  EXPECT_EQ(with([](MechanismState& s) { s.joints.pop_back(); }), "start state: joint 'crank_coupler' missing");
  EXPECT_EQ(with([](MechanismState& s) {
              s.joints.push_back({"elbow", 0, 0});
            }),
            "start state: joint 'elbow' is not in four_bar_flexible.urdf");
  EXPECT_EQ(with([](MechanismState& s) {
              s.joints.push_back({"coupler_rocker", 0, 0});
            }),
            "start state: joint 'coupler_rocker' is a loop joint (its state follows the tree's)");
  EXPECT_EQ(with([](MechanismState& s) { s.beams.clear(); }),
            "start state: flexible link 'coupler' missing (its beam has 9 nodes (4 3-node elements))");
  EXPECT_EQ(with([](MechanismState& s) { s.beams[0].nodes.pop_back(); }),
            "start state: flexible link 'coupler' has 8 nodes, its beam 9 nodes (4 3-node elements)");
  EXPECT_EQ(with([](MechanismState& s) {
              s.beams.push_back({"crank", s.beams[0].nodes});
            }),
            "start state: nodes of link 'crank', which is not flexible");
  // The drive turns at 20 rad/s.
  EXPECT_EQ(with([](MechanismState& s) { s.joints[0].u = 21; }),
            "start state: joint 'crank_drive''s speed (its drive's) is off by 1 (tolerance 2e-11)");
  // The coupler's node 0 sits on the crank pin; the size is 0.4 m.
  EXPECT_EQ(with([](MechanismState& s) { s.beams[0].nodes[0].y += 1e-6; }),
            "start state: flexible link 'coupler''s node 0 y (at its joint) is off by 1e-06 (tolerance 4e-10)");
  // The rocker turned off the coupler's end opens the loop.
  const std::string open = with([](MechanismState& s) { s.joints[1].q += 1e-3; });
  EXPECT_EQ(open.rfind("start state: loop_joint 'coupler_rocker''s closure is off by ", 0), 0u) << open;
  const std::string moving = with([](MechanismState& s) { s.joints[1].u += 1e-3; });
  EXPECT_EQ(moving.rfind("start state: loop_joint 'coupler_rocker''s velocity error is off by ", 0), 0u) << moving;
}

}  // namespace
}  // namespace flexcrank::simbody
