// Harmonic balance and Floquet cost (the speed goals in docs/benchmarks.md).
//   bench_hb --benchmark_filter=. [--benchmark_min_time=0.5]
#include <cmath>
#include <string>

#include <benchmark/benchmark.h>

#include "flexcrank/hb/floquet.h"
#include "flexcrank/hb/harmonic_balance.h"
#include "flexcrank/hb/steady_state.h"
#include "flexcrank/model/model_loader.h"

namespace {

using flexcrank::mechanism::Kinematics;

flexcrank::mechanism::PeriodicModel seed_model(int elements, int modes = 0) {
  flexcrank::model::MechanismSpec s =
      flexcrank::model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
  s.elements = elements;
  s.modes = modes;
  return flexcrank::model::make_periodic_model(s);
}

// One frequency point: args (kinematics 0 exact / 1 linear, H, n, ordering
// 0 automatic / 1 harmonic-major / 2 node-major). Counters: the plan's flop
// estimate per point and the rate it implies.
void BM_HbPoint(benchmark::State& st) {
  const Kinematics k = st.range(0) ? Kinematics::linear : Kinematics::exact;
  const auto m = seed_model(static_cast<int>(st.range(2)));
  const auto ordering = static_cast<flexcrank::hb::Ordering>(st.range(3));
  const flexcrank::hb::HarmonicBalance hb(m, k, static_cast<int>(st.range(1)), ordering);
  double W = 100;
  for (auto _ : st) {
    benchmark::DoNotOptimize(hb.solve(W));
    W = W < 1000 ? W * 1.001 : 100;  // march through a sweep
  }
  const double n = static_cast<double>(st.iterations());
  st.counters["points/s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  st.counters["flop/s"] = benchmark::Counter(n * hb.plan().flops(), benchmark::Counter::kIsRate);
  st.counters["node_major"] = hb.ordering() == flexcrank::hb::Ordering::node_major;
}
// The default model's cases, then growth in n at H = 8 and in H at n = 16
// for either ordering (harmonic-major only up to n = 64 for `exact`: ~5 s a
// point at n = 128).
void hb_point_args(benchmark::internal::Benchmark* b) {
  for (int linear : {1, 0}) {
    for (int H : {4, 8, 16, 32}) b->Args({linear, H, 4, 0});
  }
  for (int ordering : {1, 2}) {
    for (int linear : {1, 0}) {
      for (int n : {4, 8, 16, 32, 64, 128}) {
        if (ordering == 1 && n > (linear ? 128 : 64)) continue;
        b->Args({linear, 8, n, ordering});
      }
      for (int H : {4, 16, 32}) b->Args({linear, H, 16, ordering});
    }
  }
}
BENCHMARK(BM_HbPoint)->ArgNames({"linear", "H", "n", "ordering"})->Apply(hb_point_args)->Unit(benchmark::kMicrosecond);

// A 2000-point sweep, 10..10000 rad/s log-spaced, including the one-time
// Fourier transform of the coefficients (n = 4, H = 8, no Floquet).
void BM_HbSweep2000(benchmark::State& st) {
  const Kinematics k = st.range(0) ? Kinematics::linear : Kinematics::exact;
  const auto m = seed_model(4);
  for (auto _ : st) {
    const flexcrank::hb::HarmonicBalance hb(m, k, 8);
    for (int i = 0; i < 2000; ++i) benchmark::DoNotOptimize(hb.solve(10 * std::pow(1000.0, i / 1999.0)));
  }
  st.counters["points/s"] =
      benchmark::Counter(2000.0 * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HbSweep2000)->ArgNames({"linear"})->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// Modal reduction: one exact point (H = 8) of n elements reduced to K modes
// (docs/model.md "Modal reduction"); K = 0 is the full model. Args (n, K).
void BM_HbModalPoint(benchmark::State& st) {
  const auto m = seed_model(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)));
  const flexcrank::hb::HarmonicBalance hb(m, Kinematics::exact, 8);
  double W = 100;
  for (auto _ : st) {
    benchmark::DoNotOptimize(hb.solve(W));
    W = W < 1000 ? W * 1.001 : 100;
  }
  st.counters["coordinates"] = m.size();
  st.counters["points/s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HbModalPoint)
    ->ArgNames({"n", "modes"})
    ->Args({16, 0})
    ->Args({16, 1})
    ->Args({16, 4})
    ->Args({64, 0})
    ->Args({64, 4})
    ->Unit(benchmark::kMicrosecond);

// Floquet at one point of the default model with n elements, default step
// control. Args (Omega, n).
void BM_Floquet(benchmark::State& st) {
  const auto m = seed_model(static_cast<int>(st.range(1)));
  const double W = static_cast<double>(st.range(0));
  const flexcrank::mechanism::PeriodicModelAtSpeed sys(m, W, Kinematics::exact);
  const int steps = flexcrank::hb::default_floquet_steps(m, W);
  for (auto _ : st) benchmark::DoNotOptimize(flexcrank::hb::floquet(sys.homogeneous(), steps));
  st.counters["points/s"] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Floquet)
    ->ArgNames({"Omega", "n"})
    ->Args({100, 4})
    ->Args({1000, 4})
    ->Args({100, 8})
    ->Args({100, 16})
    ->Args({100, 32})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
