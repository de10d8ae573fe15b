// Work against precision of the corotational slider-crank's integrators
// (docs/benchmarks.md, "Corotational work-precision"): the default model
// with beta_R = 2e-5 s and no alpha, 100 rad/s, lambda 0.2, a prescribed
// crank; 2-node elements at n = 4 and 16, 3-node ones at n = 2 and 8 (the
// same node bodies). Every case runs R = 20 revolutions from the rigid
// start; its error is the difference of its last revolution from the same
// mesh's reference (CPodes 1e-10, the same 20 revolutions, so that what is
// left of the start-up transient is common and cancels), measured by
// revolution_difference (the largest change of the nodes' Fourier
// coefficients relative to the largest). Its cost is the thread's CPU time
// over the 20 revolutions, per revolution. Writes
// corotational_workprecision.csv and .svg to the directory given (default
// .); with --chart-only, redraws the chart from that directory's CSV.
//   ./build/bin/bench_corotational_workprecision [dir [--chart-only]]   (about 10 min on 2 cores)
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/corotational_run.h"
#include "flexcrank/simbody/planar_slider_crank.h"
#include "light_case.h"
#include "svg_chart.h"

namespace {

using namespace flexcrank;
using Kind = fe::CorotationalElementKind;
using Method = simbody::CorotationalIntegrator;

constexpr int kRevolutions = 20;
constexpr double kReferenceAccuracy = 1e-10;

struct Case {
  Case() = default;
  Case(Kind k, int n, Method m, double x) : kind(k), elements(n), method(m), setting(x) {}
  Kind kind{};
  int elements = 0;
  Method method{};
  double setting = 0;  // CPodes accuracy, or generalized-alpha steps per revolution
  double cpu_per_revolution = NAN, error = NAN;
  long realizations = 0;  // per revolution
  std::string status = "ok";
  std::vector<simbody::FlexibleSliderCrank::Sample> last;
};

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void run_case(Case& c) {
  const model::MechanismSpec s = bench::light_case(c.elements);
  const simbody::PlanarSliderCrank m(model::planar_slider_crank(s, "slider_crank", c.kind == Kind::two_node_lumped));
  simbody::CorotationalRunOptions ro;
  ro.periods = kRevolutions;
  ro.max_cpu_s = 120;  // process CPU, two threads: about 60 s of this case's
  ro.integration.method = c.method;
  if (c.method == Method::cpodes) {
    ro.accuracy = c.setting;
  } else {
    ro.integration.steps_per_period = static_cast<int>(c.setting);
  }
  const double t0 = thread_cpu_seconds();
  const simbody::CorotationalRun run = simbody::run_corotational(m, ro);
  c.cpu_per_revolution = (thread_cpu_seconds() - t0) / std::max(run.revolutions, 1);
  c.realizations = run.stats.realizations / std::max(run.revolutions, 1);
  if (run.status != simbody::CorotationalRun::Status::ok) {
    c.status = run.message;
    return;
  }
  c.last = run.last_revolution;
}

bool is_reference(const Case& c) {
  return c.method == Method::cpodes && c.setting == kReferenceAccuracy;
}

// Every case's error against its mesh's reference (the reference's own: 0).
void measure_errors(std::vector<Case>& cases) {
  for (const Case& r : cases) {
    if (!is_reference(r) || r.last.empty()) continue;
    for (Case& c : cases) {
      if (c.kind == r.kind && c.elements == r.elements && !is_reference(c) && !c.last.empty()) {
        c.error = simbody::revolution_difference(r.last, c.last, false);
      }
    }
  }
}

std::vector<Case> grid() {
  std::vector<Case> cases;
  const std::pair<Kind, int> meshes[] = {{Kind::two_node_lumped, 16},
                                         {Kind::three_node_lobatto, 8},
                                         {Kind::two_node_lumped, 4},
                                         {Kind::three_node_lobatto, 2}};
  for (const auto& [kind, n] : meshes) {
    for (double a : {kReferenceAccuracy, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5}) cases.emplace_back(kind, n, Method::cpodes, a);
    for (double steps : {400, 800, 1600, 3200, 6400}) cases.emplace_back(kind, n, Method::generalized_alpha, steps);
  }
  return cases;
}

std::string label(const Case& c) {
  return fe::element_name(c.kind) + " n=" + std::to_string(c.elements) +
         (c.method == Method::cpodes ? ", CPodes" : ", generalized-alpha");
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
    c.method = f[2] == "cpodes" ? Method::cpodes : Method::generalized_alpha;
    c.setting = std::stod(f[3]);
    c.cpu_per_revolution = std::stod(f[4]);
    c.realizations = std::stol(f[5]);
    c.error = std::stod(f[6]);
    c.status = f[7];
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
    csv << fe::element_name(c.kind) << "," << c.elements << ","
        << (c.method == Method::cpodes ? "cpodes" : "generalized_alpha") << "," << c.setting << ","
        << c.cpu_per_revolution << "," << c.realizations << "," << c.error << "," << status << "\n";
  }
}

// The table.
void print_table(const std::vector<Case>& cases) {
  std::printf("%-7s %3s %-18s %9s %12s %13s %10s  %s\n", "element", "n", "integrator", "setting", "s/revolution",
              "realizations", "error", "status");
  for (const Case& c : cases) {
    std::printf("%-7s %3d %-18s %9g %12.4f %13ld %10.2e  %s\n", fe::element_name(c.kind).c_str(), c.elements,
                c.method == Method::cpodes ? "cpodes" : "generalized-alpha", c.setting, c.cpu_per_revolution,
                c.realizations, c.error, c.status.c_str());
  }
}

// One panel per node count (5 and 17 node bodies): a series per mesh and
// integrator in the grid's order, the peer's frozen point and the goal (3
// times its CPU) at its error class.
chart::Panel panel(const std::vector<Case>& cases, int node_bodies, double exudyn_s) {
  chart::Panel p;
  p.title = std::to_string(node_bodies) + " node bodies";
  p.xlabel = "CPU per revolution [s]";
  p.ylabel = "error (relative, against CPodes 1e-10)";
  int style = 0;
  for (const Case& c : cases) {
    const int nodes = c.kind == Kind::two_node_lumped ? c.elements + 1 : 2 * c.elements + 1;
    if (nodes != node_bodies || is_reference(c) || !(c.error > 0)) continue;
    const std::string l = label(c);
    auto it = std::find_if(p.series.begin(), p.series.end(), [&](const chart::Series& s) { return s.label == l; });
    if (it == p.series.end()) it = p.series.insert(p.series.end(), chart::Series{l, {}, {}, style++});
    it->x.push_back(c.cpu_per_revolution);
    it->y.push_back(c.error);
  }
  p.series.push_back({"Exudyn 2-node, T/800 (frozen)", {exudyn_s}, {7.5e-6}, 4});
  p.series.push_back({"goal: 3 x Exudyn's CPU", {3 * exudyn_s}, {7.5e-6}, 5});
  return p;
}

void report(const std::string& dir, const std::vector<Case>& cases) {
  print_table(cases);
  std::ofstream(dir + "/corotational_workprecision.svg") << chart::svg_chart(
      "The corotational slider-crank: work against precision (default model, beta 2e-5 s, 100 rad/s, lambda 0.2)",
      {panel(cases, 5, 0.0115), panel(cases, 17, 0.040)}, 2,
      "flexcrank: 20 revolutions from the rigid start, thread CPU per revolution, 2-core VM; CPodes at "
      "1e-5 ... 1e-9 (1e-6 at 17 node bodies: step collapse, off the chart), generalized-alpha at 400 ... 6400 "
      "steps. Exudyn 1.11 (frozen, same machine class): T/800, its time error 7.5e-6.");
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
    bench::run_on_two_threads(cases, run_case);
    measure_errors(cases);
    write_csv(dir + "/corotational_workprecision.csv", cases);
  }
  report(dir, cases);
  return 0;
}
