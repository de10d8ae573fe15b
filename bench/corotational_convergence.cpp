// Accuracy per node of the corotational beam's two elements on the
// slider-crank (docs/model.md, "Accuracy per node"): the default model with
// beta_R = 2e-5 s and no alpha, 100 rad/s, lambda 0.2; the steady swing
// (max - min over a revolution) of the midspan deflection from the chord AB.
// Each case runs 40 revolutions from the rigid start (distance from the
// steady state ~2e-7 of the swing) at CPodes accuracy 1e-10 (time error
// ~3e-9) with 2000 samples per revolution (sampling ~3e-7); with E x 10, 12
// revolutions (the damping acts 10 times faster). Each element's converged
// value is Richardson's on its three finest meshes, with the order they
// show. The prescribed-frame model with geometric stiffness (harmonic
// balance, 64 elements, H = 16) gives the model difference. Writes
// corotational_convergence.csv and .svg to the directory given (default .);
// with --chart-only, redraws them from that directory's CSV.
//   ./build/bin/bench_corotational_convergence [dir [--chart-only]]   (25 min on 2 cores)
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/corotational_run.h"
#include "flexcrank/simbody/planar_slider_crank.h"
#include "light_case.h"
#include "svg_chart.h"

namespace {

using namespace flexcrank;
using Kind = fe::CorotationalElementKind;

struct Case {
  Kind kind;
  int elements;
  double E_factor;
  double swing = NAN;  // [m]
  int nodes = 0;
};

void run_case(Case& c) {
  const model::MechanismSpec s = bench::light_case(c.elements, c.E_factor);
  const simbody::PlanarSliderCrank m(model::planar_slider_crank(s, "slider_crank", c.kind == Kind::two_node_lumped));
  simbody::CorotationalRunOptions ro;
  ro.periods = c.E_factor > 1 ? 12 : 40;
  ro.accuracy = 1e-10;
  ro.samples = 2000;
  ro.max_cpu_s = 1e5;
  const simbody::CorotationalRun run = simbody::run_corotational(m, ro);
  c.nodes = m.rod().nodes();
  if (run.status != simbody::CorotationalRun::Status::ok) return;
  const simbody::RevolutionSummary sum = simbody::summarize_revolution(run.last_revolution);
  c.swing = sum.deflection_max - sum.deflection_min;
}

// The prescribed-frame model's swing of the same measure: in the rigid rod
// frame A = 0, B = (L + u_B, v_B) with v_B = u_B tan(phi), the midspan
// point (L / 2 + u_m, v_m); its distance from the chord, on 20000 angles.
double hb_swing(double E_factor) {
  model::MechanismSpec s = bench::light_case(64, E_factor);
  s.geometric_stiffness = true;
  const mechanism::PeriodicModel pm = model::make_periodic_model(s);
  const hb::HarmonicBalance hb(pm, mechanism::Kinematics::exact, 16);
  const hb::PeriodicSolution x = hb.solve(s.Omega).solution;
  const int mid = pm.mid_node() + 1, last = s.elements + 1;
  const int iv = x.find("v_" + std::to_string(mid)), iu = x.find("u_" + std::to_string(mid)),
            iB = x.find("u_" + std::to_string(last));
  double lo = INFINITY, hi = -INFINITY;
  for (int k = 0; k < 20000; ++k) {
    const double th = 2 * M_PI * k / 20000, phi = std::asin(s.lambda() * std::sin(th));
    const Eigen::VectorXd q = x.at(th);
    const double uB = q[iB], vB = uB * std::tan(phi);
    const double d = ((s.L + uB) * q[iv] - vB * (s.L / 2 + q[iu])) / std::hypot(s.L + uB, vB);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return hi - lo;
}

// Richardson on the three finest of `cases` (elements n, 2n, 4n, in order).
struct Extrapolation {
  double value, order;
};
Extrapolation richardson(const std::vector<const Case*>& cases) {
  const size_t k = cases.size();
  const double a = cases[k - 3]->swing, b = cases[k - 2]->swing, c = cases[k - 1]->swing;
  const double p = std::log2((a - b) / (b - c));
  return {c + (c - b) / (std::pow(2.0, p) - 1), p};
}

// The cases and the prescribed-frame swings (E factor, swing) of an
// earlier run, from its CSV (to redraw the chart without the runs).
void read_csv(const std::string& path, std::vector<Case>& cases, std::vector<std::pair<double, double>>& hb) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);  // header
  cases.clear();
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string name, field;
    std::getline(row, name, ',');
    std::vector<double> v;
    while (std::getline(row, field, ',')) v.push_back(std::stod(field));
    if (v.size() != 5) throw std::runtime_error(path + ": bad row " + line);
    Kind kind{};
    if (name == "hb-prescribed-frame") {
      hb.emplace_back(v[0], v[3]);
    } else if (fe::parse_element_kind(name, kind)) {
      Case c{kind, static_cast<int>(v[1]), v[0]};
      c.nodes = static_cast<int>(v[2]);
      c.swing = v[3];
      cases.push_back(c);
    }
  }
}

std::vector<const Case*> select(const std::vector<Case>& cases, Kind kind, double E) {
  std::vector<const Case*> r;
  for (int n : {4, 8, 16, 32}) {
    for (const Case& c : cases) {
      if (c.kind == kind && c.E_factor == E && c.elements == n) r.push_back(&c);
    }
  }
  return r;
}

// The table, the CSV and the chart: each element against its own limit,
// and the 3-node limit against the prescribed-frame model.
void report(const std::string& dir, const std::vector<Case>& cases, const std::vector<std::pair<double, double>>& hb,
            bool write_csv) {
  std::ostringstream csv;
  csv.precision(12);
  csv << "element,E_factor,elements,node_bodies,swing_m,relative_to_converged\n";
  chart::Panel p;
  p.title = "midspan swing against each element's own limit";
  p.xlabel = "node bodies";
  p.ylabel = "|relative error|";
  std::printf("%-8s %5s %9s %6s %16s %14s\n", "element", "E x", "elements", "nodes", "swing [m]", "relative");
  double converged3[2] = {0, 0};
  for (double E : {1.0, 10.0}) {
    for (Kind kind : {Kind::two_node_lumped, Kind::three_node_lobatto}) {
      const std::vector<const Case*> c = select(cases, kind, E);
      if (c.size() < 3) continue;
      const Extrapolation x = richardson(c);
      chart::Series s{fe::element_name(kind) + (E > 1 ? ", E x 10" : ""), {}, {}};
      for (const Case* k : c) {
        const double rel = k->swing / x.value - 1;
        std::printf("%-8s %5g %9d %6d %16.10e %+14.3e\n", fe::element_name(kind).c_str(), E, k->elements, k->nodes,
                    k->swing, rel);
        csv << fe::element_name(kind) << "," << E << "," << k->elements << "," << k->nodes << "," << k->swing << ","
            << rel << "\n";
        s.x.push_back(k->nodes);
        s.y.push_back(std::abs(rel));
      }
      std::printf("%-8s %5g converged %.10e (Richardson, observed order %.2f)\n", fe::element_name(kind).c_str(), E,
                  x.value, x.order);
      if (kind == Kind::three_node_lobatto) converged3[E > 1] = x.value;
      p.series.push_back(s);
    }
  }
  // The peer's figures against its own converged value 1.282415e-3 m
  // (frozen; docs/model.md).
  p.series.push_back({"Exudyn 2-node (frozen)", {5, 17}, {0.103, 6.5e-3}});
  p.series.push_back({"Exudyn 3-node (frozen)", {9}, {3.5e-5}});
  for (const auto& [E, h] : hb) {
    const double c = converged3[E > 1];
    std::printf("E x %g: prescribed frame + geometric stiffness (hb, 64 elements) %.10e: corotational - hb %+.3e\n", E,
                h, c / h - 1);
    csv << "hb-prescribed-frame," << E << ",64,65," << h << "," << c / h - 1 << "\n";
  }
  if (write_csv) std::ofstream(dir + "/corotational_convergence.csv") << csv.str();
  std::ofstream(dir + "/corotational_convergence.svg")
      << chart::svg_chart("The corotational beam: accuracy per node (default model, 100 rad/s, lambda 0.2)", {p}, 1,
                          "flexcrank: 40 revolutions (12 with E x 10), CPodes 1e-10, 2000 samples per revolution; "
                          "each element against its own Richardson limit. Exudyn's points: its 2-node and 3-node "
                          "elements against its converged value (frozen figures, docs/model.md).");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  // The longest first, so that the two threads finish together.
  std::vector<Case> cases = {{Kind::three_node_lobatto, 16, 1},  {Kind::two_node_lumped, 32, 1},
                             {Kind::three_node_lobatto, 16, 10}, {Kind::two_node_lumped, 16, 1},
                             {Kind::three_node_lobatto, 8, 1},   {Kind::three_node_lobatto, 8, 10},
                             {Kind::two_node_lumped, 8, 1},      {Kind::three_node_lobatto, 4, 1},
                             {Kind::three_node_lobatto, 4, 10},  {Kind::two_node_lumped, 4, 1}};
  std::vector<std::pair<double, double>> hb;
  const bool chart_only = argc > 2 && std::string(argv[2]) == "--chart-only";
  if (chart_only) {
    read_csv(dir + "/corotational_convergence.csv", cases, hb);
  } else {
    bench::run_on_two_threads(cases, run_case);
    for (double E : {1.0, 10.0}) hb.emplace_back(E, hb_swing(E));
  }
  report(dir, cases, hb, !chart_only);
  return 0;
}
