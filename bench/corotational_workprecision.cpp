// Work against precision of the corotational slider-crank's integrators
// (docs/benchmarks.md, "Corotational work-precision"): the default model
// with beta_R = 2e-5 s and no alpha, 100 rad/s, lambda 0.2, a prescribed
// crank; 2-node elements at n = 4 and 16, 3-node ones at n = 2 and 8 (the
// same node bodies). The error is that of the steady state: every mesh is
// first settled, 40 revolutions from the rigid start under CPodes 1e-8
// (the slowest transient decays like 0.72 a revolution: 2e-6 of it is
// left); then every case runs R = 20 revolutions from that state, which
// takes it to its own periodic state (what is left of the start's
// distance to it: 0.72^20 = 1.4e-3 of that distance, which is the case's
// own error or the settling's 2e-6, whichever is larger). Its error is the
// difference of its last revolution from the same mesh's reference (CPodes
// 1e-10 from the same state, or generalized-alpha at kStandInSteps where
// that does not finish), measured by revolution_difference (the
// largest change of the nodes' Fourier coefficients relative to the
// largest). Its cost is the thread's CPU time over the 20 revolutions, per
// revolution. Writes corotational_workprecision.csv and .svg to the
// directory given (default .); with --chart-only, redraws the chart from
// that directory's CSV.
//   ./build/bin/bench_corotational_workprecision [dir [--chart-only]]   (about 3 min on 2 cores)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/corotational_run.h"
#include "flexcrank/simbody/corotational_start.h"
#include "flexcrank/simbody/planar_slider_crank.h"
#include "light_case.h"
#include "svg_chart.h"

namespace {

using namespace flexcrank;
using Kind = fe::CorotationalElementKind;
using Method = simbody::CorotationalIntegrator;

constexpr int kRevolutions = 20, kSettle = 40, kSamples = bench::kSamplesPerRevolution;
constexpr double kReferenceAccuracy = 1e-10, kSettleAccuracy = 1e-8;
// The reference should CPodes 1e-10 not finish (it did not on 17 node
// bodies before the planar runs drove CPodes with their own error
// weights: docs/benchmarks.md, "The CPodes collapse"): generalized-alpha
// at this many steps, its error ~4e-8 by its h^2 law, checked against
// CPodes 1e-10 (4.1e-8 to 6.1e-8 on the four meshes, 2026-12-25).
constexpr int kStandInSteps = 12800;

// The meshes, the slowest first (run_on_two_threads takes them in order).
const std::pair<Kind, int> kMeshes[] = {{Kind::two_node_lumped, 16},
                                        {Kind::three_node_lobatto, 8},
                                        {Kind::two_node_lumped, 4},
                                        {Kind::three_node_lobatto, 2}};

struct Case {
  Case() = default;
  Case(Kind k, int n, Method m, double x) : kind(k), elements(n), method(m), setting(x) {}
  Kind kind{};
  int elements = 0;
  Method method{};
  double setting = 0;  // CPodes accuracy, or a fixed-step method's steps per revolution
  double cpu_per_revolution = NAN, error = NAN;
  long realizations = 0;  // per revolution
  std::string status = "ok";
  bool reference = false;  // its mesh's reference (status "reference")
  std::vector<simbody::FlexibleSliderCrank::Sample> last;
};

// A mesh and its settled state (as the state file's numbers: each case
// builds its own system, as the two threads must not share one).
struct Mesh {
  Mesh(Kind k, int n) : kind(k), elements(n) {}
  Kind kind;
  int elements;
  simbody::CorotationalStart start;
};

std::unique_ptr<simbody::PlanarSliderCrank> make_mechanism(Kind kind, int n) {
  return std::make_unique<simbody::PlanarSliderCrank>(
      model::planar_slider_crank(bench::light_case(n), "slider_crank", kind == Kind::two_node_lumped));
}

// The case's revolutions from `start`, under a CPU cap: process CPU, two
// threads, so about 120 s of this case's (600 s for the reference's
// candidates).
simbody::TransientOptions revolutions(const Case& c, const simbody::PlanarSliderCrank& m, const SimTK::State& start,
                                      int count) {
  simbody::TransientOptions o = bench::revolutions(c.method, c.setting, m.nominal().Omega, start.getTime(), count);
  const bool candidate = c.method == Method::cpodes              ? c.setting == kReferenceAccuracy
                         : c.method == Method::generalized_alpha ? c.setting == kStandInSteps
                                                                 : false;
  o.max_cpu_s = candidate ? 1200 : 240;
  return o;
}

void settle(Mesh& mesh) {
  const auto m = make_mechanism(mesh.kind, mesh.elements);
  const SimTK::State rigid = m->initial_state();
  simbody::TransientOptions o =
      bench::revolutions(Method::cpodes, kSettleAccuracy, m->nominal().Omega, rigid.getTime(), kSettle);
  o.dt = o.t_end - rigid.getTime();  // only the end is needed
  o.max_cpu_s = 1200;
  const simbody::TransientRun run = simbody::run_transient(*m, rigid, o);
  if (run.status != simbody::CorotationalRun::Status::ok) throw std::runtime_error("settling: " + run.message);
  mesh.start = simbody::start_of(*m, run.final_state);
}

void run_case(Case& c, const Mesh& mesh) {
  const auto m = make_mechanism(c.kind, c.elements);
  const SimTK::State start = simbody::state_from(*m, mesh.start);
  const double t0 = bench::thread_cpu_seconds();
  const simbody::TransientRun run = simbody::run_transient(*m, start, revolutions(c, *m, start, kRevolutions));
  c.cpu_per_revolution = (bench::thread_cpu_seconds() - t0) / kRevolutions;
  c.realizations = run.stats.realizations / kRevolutions;
  if (run.status != simbody::CorotationalRun::Status::ok) {
    c.status = run.message;
    return;
  }
  if (run.history.size() != static_cast<size_t>(kRevolutions * kSamples + 1)) {
    throw std::runtime_error("expected " + std::to_string(kRevolutions * kSamples + 1) + " samples, got " +
                             std::to_string(run.history.size()));
  }
  const auto end = run.history.end() - 1;  // the next revolution's first sample closes the last
  c.last.assign(end - kSamples, end);
}

// The method's name in the chart's legend.
const char* method_label(Method m) {
  switch (m) {
    case Method::cpodes:
      return "CPodes";
    case Method::generalized_alpha:
      return "generalized-alpha";
    case Method::radau:
      break;
  }
  return "Radau IIA";
}

// The method's name in the CSV (underscores), and back.
std::string csv_name(Method m) {
  std::string name = simbody::to_string(m);
  for (char& ch : name) ch = ch == '-' ? '_' : ch;
  return name;
}
Method from_csv_name(const std::string& name) {
  for (const Method m : {Method::cpodes, Method::generalized_alpha, Method::radau}) {
    if (csv_name(m) == name) return m;
  }
  throw std::runtime_error("bad method " + name);
}

std::string label(const Case& c) {
  return fe::element_name(c.kind) + " n=" + std::to_string(c.elements) + ", " + method_label(c.method);
}

// Every case's error against its mesh's reference: CPodes 1e-10, or where
// that did not finish generalized-alpha at kStandInSteps.
void measure_errors(std::vector<Case>& cases) {
  for (const auto& [kind, n] : kMeshes) {
    auto find = [&, kind = kind, n = n](Method method, double setting) -> Case* {
      for (Case& c : cases) {
        if (c.kind == kind && c.elements == n && c.method == method && c.setting == setting && !c.last.empty()) {
          return &c;
        }
      }
      return nullptr;
    };
    Case* r = find(Method::cpodes, kReferenceAccuracy);
    if (r == nullptr) r = find(Method::generalized_alpha, kStandInSteps);
    if (r == nullptr)
      throw std::runtime_error(fe::element_name(kind) + " n=" + std::to_string(n) + ": no reference finished");
    r->reference = true;
    r->status = "reference";
    for (Case& c : cases) {
      if (c.kind == kind && c.elements == n && !c.reference && !c.last.empty()) {
        c.error = simbody::revolution_difference(r->last, c.last, false);
      }
    }
  }
}

std::vector<Case> grid() {
  std::vector<Case> cases;
  for (const auto& [kind, n] : kMeshes) {
    for (double a : {kReferenceAccuracy, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5}) cases.emplace_back(kind, n, Method::cpodes, a);
    for (double steps : {400, 800, 1000, 1600, 3200, 6400, kStandInSteps})
      cases.emplace_back(kind, n, Method::generalized_alpha, steps);
    for (double steps : {200, 400, 800}) cases.emplace_back(kind, n, Method::radau, steps);
  }
  return cases;
}

void read_csv(const std::string& path, std::vector<Case>& cases) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);  // header
  cases.clear();
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::vector<std::string> f;
    for (std::string x; std::getline(row, x, ',');) f.push_back(x);
    if (f.size() != 8) throw std::runtime_error(path + ": bad row " + line);
    Case c;
    if (!fe::parse_element_kind(f[0], c.kind)) throw std::runtime_error(path + ": bad element " + f[0]);
    c.elements = std::stoi(f[1]);
    c.method = from_csv_name(f[2]);
    c.setting = std::stod(f[3]);
    c.cpu_per_revolution = std::stod(f[4]);
    c.realizations = std::stol(f[5]);
    c.error = std::stod(f[6]);
    c.status = f[7];
    c.reference = c.status == "reference";
    cases.push_back(c);
  }
}

void write_csv(const std::string& path, const std::vector<Case>& cases) {
  std::ofstream csv(path);
  csv.precision(6);
  csv << "element,elements,method,setting,cpu_s_per_revolution,realizations_per_revolution,error,status\n";
  for (const Case& c : cases) {
    std::string status = c.status;
    for (char& ch : status) ch = ch == ',' ? ';' : ch;
    csv << fe::element_name(c.kind) << "," << c.elements << "," << csv_name(c.method) << "," << c.setting << ","
        << c.cpu_per_revolution << "," << c.realizations << "," << c.error << "," << status << "\n";
  }
}

// The table.
void print_table(const std::vector<Case>& cases) {
  std::printf("%-7s %3s %-18s %9s %12s %13s %10s  %s\n", "element", "n", "integrator", "setting", "s/revolution",
              "realizations", "error", "status");
  for (const Case& c : cases) {
    std::printf("%-7s %3d %-18s %9g %12.4f %13ld %10.2e  %s\n", fe::element_name(c.kind).c_str(), c.elements,
                simbody::to_string(c.method), c.setting, c.cpu_per_revolution, c.realizations, c.error,
                c.status.c_str());
  }
}

// One panel per node count (5 and 17 node bodies): a series per mesh and
// integrator in the grid's order, the peer's frozen point and the goal (3
// times its CPU) at its error class.
chart::Panel panel(const std::vector<Case>& cases, int node_bodies, double exudyn_s) {
  chart::Panel p;
  p.title = std::to_string(node_bodies) + " node bodies";
  p.xlabel = "CPU per revolution [s]";
  p.ylabel = "steady-state error (relative, against the reference)";
  int style = 0;
  for (const Case& c : cases) {
    const int nodes = c.kind == Kind::two_node_lumped ? c.elements + 1 : 2 * c.elements + 1;
    if (nodes != node_bodies || c.reference || !(c.error > 0)) continue;
    const std::string l = label(c);
    auto it = std::find_if(p.series.begin(), p.series.end(), [&](const chart::Series& s) { return s.label == l; });
    if (it == p.series.end()) it = p.series.insert(p.series.end(), chart::Series{l, {}, {}, style++});
    it->x.push_back(c.cpu_per_revolution);
    it->y.push_back(c.error);
  }
  // The peer and the goal after the six series (two meshes, three methods).
  p.series.push_back({"Exudyn 2-node, T/800 (frozen)", {exudyn_s}, {7.5e-6}, 6});
  p.series.push_back({"goal: 3 x Exudyn's CPU", {3 * exudyn_s}, {7.5e-6}, 7});
  return p;
}

void report(const std::string& dir, const std::vector<Case>& cases) {
  print_table(cases);
  std::ofstream(dir + "/corotational_workprecision.svg") << chart::svg_chart(
      "The corotational slider-crank: work against precision (default model, beta 2e-5 s, 100 rad/s, lambda 0.2)",
      {panel(cases, 5, 0.0115), panel(cases, 17, 0.040)}, 2,
      "flexcrank: the steady state (20 revolutions from the settled state), thread CPU per revolution, 2-core VM; "
      "CPodes at "
      "1e-5 ... 1e-9 (a setting that does not finish is off the chart), generalized-alpha at 400 ... 12800 steps "
      "(the reference should CPodes 1e-10 not finish), Radau IIA at 200, 400 and 800 steps. The VM's CPU drifts up to "
      "2x (the CSV has the realizations). "
      "Exudyn "
      "1.11 (frozen, same machine class): T/800, its time error 7.5e-6.");
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const bool chart_only = argc > 2 && std::string(argv[2]) == "--chart-only";
  std::vector<Case> cases;
  if (chart_only) {
    read_csv(dir + "/corotational_workprecision.csv", cases);
  } else {
    cases = grid();
    std::vector<Mesh> meshes;
    for (const auto& [kind, n] : kMeshes) meshes.emplace_back(kind, n);
    bench::run_on_two_threads(meshes, settle);
    bench::run_on_two_threads(cases, [&](Case& c) {
      for (const Mesh& m : meshes) {
        if (m.kind == c.kind && m.elements == c.elements) run_case(c, m);
      }
    });
    measure_errors(cases);
    write_csv(dir + "/corotational_workprecision.csv", cases);
  }
  report(dir, cases);
  return 0;
}
