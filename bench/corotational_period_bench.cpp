// CPU per simulated period of the corotational slider-crank, the planar
// mechanism that `flexcrank corotational` runs, in the case the peer's
// figures are for (docs/benchmarks.md, "Corotational
// work-precision"): the default model with beta_R = 2e-5 s and no alpha,
// 100 rad/s, lambda 0.2, a prescribed crank. Each iteration integrates one
// revolution (200 samples) from the state 3 revolutions after the rigid
// start; the counters are per revolution. The settings are those near the
// peer's error class, 7.5e-6, by the steady state's error that
// bench_corotational_workprecision measures (CPodes 1e-7 or 1e-8;
// generalized-alpha at 800 steps, the peer's step, and at 1000, the
// fewest a revolution of 200 samples takes that reach the class), and
// Radau IIA at 200 steps, 70 times below the class. Radau IIA makes a
// Newton matrix for each step of a revolution in its first and keeps them
// for the next (radau_iia.h), so its rows integrate kRadauRevolutions
// revolutions an iteration, what a steady-state run from a settled state
// takes, and report the time per revolution as well (s_per_revolution).
// Near a periodic steady state its steps start Newton from their own stages
// of the revolution before and take one iteration instead of two: the
// radau:200/settled rows start from kSettledRevolutions revolutions after
// the rigid start (under Radau IIA itself), where the change between
// revolutions is that of a steady state to the default tolerance, 1e-6.
// corotational_realization/... is what one realization costs, from new
// coordinates through each stage (a Newton iterate's is through
// Acceleration), on the same scene.
//   ./build/bin/bench_corotational_period
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/corotational_run.h"
#include "flexcrank/simbody/planar_slider_crank.h"
#include "light_case.h"

namespace {

using namespace flexcrank;
using Kind = fe::CorotationalElementKind;
using Method = simbody::CorotationalIntegrator;

constexpr int kWarmRevolutions = 3, kSettledRevolutions = 40;

struct Scene {
  std::unique_ptr<simbody::PlanarSliderCrank> mechanism;
  SimTK::State start;  // `warm` revolutions from the rigid start
};

// The scene of a mesh and integrator setting, made once, its start `warm`
// revolutions from the rigid start.
const Scene& scene(Kind kind, int n, Method method, double setting, int warm) {
  static std::map<std::tuple<int, int, int, double, int>, Scene> scenes;
  const auto key = std::make_tuple(static_cast<int>(kind), n, static_cast<int>(method), setting, warm);
  auto it = scenes.find(key);
  if (it != scenes.end()) return it->second;
  const model::MechanismSpec s = bench::light_case(n);
  Scene sc;
  sc.mechanism = std::make_unique<simbody::PlanarSliderCrank>(
      model::planar_slider_crank(s, "slider_crank", kind == Kind::two_node_lumped));
  const SimTK::State rigid = sc.mechanism->initial_state();
  const simbody::TransientRun run =
      simbody::run_transient(*sc.mechanism, rigid, bench::revolutions(method, setting, s.Omega, 0, warm));
  if (run.status != simbody::CorotationalRun::Status::ok) throw std::runtime_error(run.message);
  sc.start = run.final_state;
  return scenes.emplace(key, std::move(sc)).first->second;
}

constexpr int kRadauRevolutions = 20;

void BM_CorotationalPeriod(benchmark::State& state, Kind kind, int n, Method method, double setting, int warm) {
  const Scene& sc = scene(kind, n, method, setting, warm);
  const int revolutions = method == Method::radau ? kRadauRevolutions : 1;
  const simbody::TransientOptions o =
      bench::revolutions(method, setting, sc.mechanism->nominal().Omega, sc.start.getTime(), revolutions);
  long steps = 0, iterations = 0, realizations = 0, jacobians = 0;
  const double cpu0 = bench::thread_cpu_seconds();
  for (auto _ : state) {
    const simbody::TransientRun run = simbody::run_transient(*sc.mechanism, sc.start, o);
    if (run.status != simbody::CorotationalRun::Status::ok) {
      state.SkipWithError(run.message.c_str());
      return;
    }
    steps += run.stats.steps;
    iterations += run.stats.iterations;
    realizations += run.stats.realizations;
    jacobians += run.stats.jacobians;
  }
  const double runs = static_cast<double>(state.iterations()) * revolutions;
  state.counters["steps"] = static_cast<double>(steps) / runs;
  state.counters["iterations"] = static_cast<double>(iterations) / runs;
  state.counters["realizations"] = static_cast<double>(realizations) / runs;
  if (simbody::is_fixed_step(method)) state.counters["jacobians"] = static_cast<double>(jacobians) / runs;
  state.counters["s_per_revolution"] = (bench::thread_cpu_seconds() - cpu0) / runs;
}

// From a state whose q just changed (as a Newton iterate's do) through
// `stage`.
void BM_Realization(benchmark::State& state, Kind kind, int n, SimTK::Stage stage) {
  const Scene& sc = scene(kind, n, Method::cpodes, 1e-8, kWarmRevolutions);
  const SimTK::MultibodySystem& system = sc.mechanism->system();
  SimTK::State s = sc.start;
  system.realize(s, SimTK::Stage::Acceleration);
  const SimTK::Vector q = s.getQ();
  double sign = 1;
  for (auto _ : state) {
    SimTK::Vector& uq = s.updQ();
    for (int i = 0; i < uq.size(); ++i) uq[i] = q[i] * (1 + sign * 1e-12);
    sign = -sign;
    system.realize(s, stage);
    benchmark::DoNotOptimize(s.getSystemStage());
  }
}

void register_all() {
  const std::pair<Kind, int> meshes[] = {{Kind::two_node_lumped, 4},
                                         {Kind::two_node_lumped, 16},
                                         {Kind::three_node_lobatto, 2},
                                         {Kind::three_node_lobatto, 8}};
  for (const auto& [kind, n] : meshes) {
    const std::string name = std::string("corotational_period/") + fe::element_name(kind) + "/n:" + std::to_string(n);
    for (double a : {1e-7, 1e-8}) {
      benchmark::RegisterBenchmark((name + "/cpodes:" + (a == 1e-7 ? "1e-7" : "1e-8")).c_str(), BM_CorotationalPeriod,
                                   kind, n, Method::cpodes, a, kWarmRevolutions)
          ->Unit(benchmark::kMillisecond);
    }
    for (int steps : {800, 1000}) {
      benchmark::RegisterBenchmark((name + "/generalized_alpha:" + std::to_string(steps)).c_str(),
                                   BM_CorotationalPeriod, kind, n, Method::generalized_alpha, steps, kWarmRevolutions)
          ->Unit(benchmark::kMillisecond);
    }
    const std::string radau = name + "/radau:" + std::to_string(simbody::kRadauSteps);
    benchmark::RegisterBenchmark(radau.c_str(), BM_CorotationalPeriod, kind, n, Method::radau, simbody::kRadauSteps,
                                 kWarmRevolutions)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((radau + "/settled").c_str(), BM_CorotationalPeriod, kind, n, Method::radau,
                                 simbody::kRadauSteps, kSettledRevolutions)
        ->Unit(benchmark::kMillisecond);
    if (kind != Kind::two_node_lumped) continue;
    const std::pair<const char*, SimTK::Stage> stages[] = {{"position", SimTK::Stage::Position},
                                                           {"velocity", SimTK::Stage::Velocity},
                                                           {"dynamics", SimTK::Stage::Dynamics},
                                                           {"acceleration", SimTK::Stage::Acceleration}};
    for (const auto& [stage_name, stage] : stages) {
      benchmark::RegisterBenchmark(
          (std::string("corotational_realization/2-node/n:") + std::to_string(n) + "/" + stage_name).c_str(),
          BM_Realization, kind, n, stage)
          ->Unit(benchmark::kMicrosecond);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
