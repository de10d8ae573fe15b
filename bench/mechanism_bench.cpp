// Cost per simulated period of `flexcrank mechanism`'s path
// (simbody::run_planar_mechanism, assembly included): the bundled rigid
// mechanisms (RK-Merson), the arm with a flexible forearm and the four-bar
// with a flexible coupler over their element counts (CPodes, and
// generalized-alpha at 800 steps a period), all at the
// CLI's default accuracy 1e-10 unless the row says otherwise; and the
// bundled slider-crank files' first turn by both paths, the planar
// mechanism (planar_slider_crank) and the corotational slider-crank.
// docs/benchmarks.md reads these rows.
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include <benchmark/benchmark.h>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/corotational_run.h"
#include "flexcrank/simbody/planar_mechanism.h"
#include "flexcrank/simbody/planar_slider_crank.h"

namespace {

using flexcrank::model::PlanarMechanismSpec;

std::string models(const std::string& name) {
  return std::string(FLEXCRANK_MODELS_DIR) + "/" + name + ".urdf";
}

// One period of spec, 36 samples: Simbody's default integrator at
// `accuracy`, or generalized-alpha at its default 800 steps a period
// (accuracy 0).
void run_periods(benchmark::State& st, const PlanarMechanismSpec& spec, double period, double accuracy) {
  const flexcrank::simbody::PlanarMechanism m(spec);
  flexcrank::simbody::PlanarRunOptions o;
  o.t_end = period;
  o.samples = 36;
  if (accuracy > 0) {
    o.accuracy = accuracy;
  } else {
    o.integrator = flexcrank::simbody::kGeneralizedAlpha;
  }
  long steps = 0;
  for (auto _ : st) {
    const flexcrank::simbody::PlanarRun r = flexcrank::simbody::run_planar_mechanism(m, o);
    steps += r.stats.steps;
    benchmark::DoNotOptimize(r.energy_balance_residual);
  }
  st.counters["steps/period"] = static_cast<double>(steps) / static_cast<double>(st.iterations());
}

// A rigid bundled mechanism driven at constant speed: one turn.
void BM_RigidMechanismPeriod(benchmark::State& st, const char* name) {
  const PlanarMechanismSpec spec = flexcrank::model::load_planar_mechanism(models(name));
  run_periods(st, spec, 2 * M_PI / std::abs(spec.drive.speed), 1e-10);
}
BENCHMARK_CAPTURE(BM_RigidMechanismPeriod, four_bar, "four_bar")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RigidMechanismPeriod, offset_slider_crank, "offset_slider_crank")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RigidMechanismPeriod, two_link_arm, "two_link_arm")->Unit(benchmark::kMillisecond);

// The offset slider-crank with Coulomb friction on its piston's guide,
// proportional to the normal force (coefficient 0.3, regularised at
// 0.01 m/s): the rigid rod makes that force the guide's reaction, found
// by realizing a trial state twice per evaluation. Against the same turn
// with a constant friction of 1 N (coefficient 0).
void BM_RigidGuideFrictionPeriod(benchmark::State& st) {
  PlanarMechanismSpec spec = flexcrank::model::load_planar_mechanism(models("offset_slider_crank"));
  for (flexcrank::model::PlanarJoint& guide : spec.joints) {
    if (guide.name != "piston_guide") continue;
    guide.friction = 1;
    guide.friction_coefficient = st.range(0) ? 0.3 : 0.0;
    guide.friction_speed = 0.01;
  }
  run_periods(st, spec, 2 * M_PI / std::abs(spec.drive.speed), 1e-10);
}
BENCHMARK(BM_RigidGuideFrictionPeriod)->ArgName("by_reaction")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The bundled model `name` with its flexible link of `elements` elements,
// or rigid with the same mass and inertia (0).
PlanarMechanismSpec with_elements(const char* name, long elements) {
  PlanarMechanismSpec spec = flexcrank::model::load_planar_mechanism(models(name));
  for (flexcrank::model::PlanarLink& l : spec.links) {
    if (!l.flexible) continue;
    if (elements == 0) {
      l.flexible = false;  // the same mass and inertia as a rigid link
      l.izz += l.beam.rho * l.beam.I * l.beam.length;
    } else {
      l.beam.elements = static_cast<int>(elements);
    }
  }
  return spec;
}

// The arm under its torque tables (period 1 s), its forearm flexible with
// range(0) elements, or rigid (0); CPodes at range(1) = -log10 of the
// accuracy, or generalized-alpha at 800 steps (range(1) = 0).
void BM_FlexibleArmPeriod(benchmark::State& st) {
  const double digits = static_cast<double>(st.range(1));
  run_periods(st, with_elements("two_link_arm_flexible", st.range(0)), 1.0, digits > 0 ? std::pow(10.0, -digits) : 0);
}
BENCHMARK(BM_FlexibleArmPeriod)
    ->ArgNames({"elements", "digits"})
    ->Args({0, 10})
    ->Args({1, 10})
    ->Args({2, 10})
    ->Args({4, 10})
    ->Args({8, 10})
    ->Args({16, 10})
    ->Args({4, 8})
    ->Args({16, 8})
    ->Args({1, 0})
    ->Args({4, 0})
    ->Args({16, 0})
    ->Unit(benchmark::kMillisecond);

// The four-bar's first turn at 20 rad/s, its coupler flexible with
// range(0) elements, or rigid (0); CPodes at 1e-10, or generalized-alpha
// at 800 steps (range(1) = 1).
void BM_FlexibleFourBarPeriod(benchmark::State& st) {
  const PlanarMechanismSpec spec = with_elements("four_bar_flexible", st.range(0));
  run_periods(st, spec, 2 * M_PI / std::abs(spec.drive.speed), st.range(1) == 1 ? 0 : 1e-10);
}
BENCHMARK(BM_FlexibleFourBarPeriod)
    ->ArgNames({"elements", "alpha"})
    ->Args({0, 0})
    ->Args({2, 0})
    ->Args({4, 0})
    ->Args({8, 0})
    ->Args({2, 1})
    ->Args({4, 1})
    ->Args({8, 1})
    ->Unit(benchmark::kMillisecond);

// A bundled slider-crank file's first 2 pi / Omega seconds from the rigid
// start (a motor's first turn takes about that), CPodes at 1e-10, 100
// samples: through `mechanism`'s run (planar) or `corotational`'s transient
// of the same planar mechanism (run_transient on a PlanarSliderCrank, the
// rod's checks on every sample).
void BM_SliderCrankFirstTurn(benchmark::State& st, const char* name, bool planar) {
  const flexcrank::model::MechanismSpec spec = flexcrank::model::load_model(models(name));
  const double T = 2 * M_PI / spec.Omega;
  long steps = 0;
  if (planar) {
    const flexcrank::simbody::PlanarMechanism m(flexcrank::model::planar_slider_crank(spec, name));
    flexcrank::simbody::PlanarRunOptions o;
    o.t_end = T;
    o.samples = 100;
    for (auto _ : st) steps += flexcrank::simbody::run_planar_mechanism(m, o).stats.steps;
  } else {
    const flexcrank::simbody::PlanarSliderCrank m(flexcrank::model::planar_slider_crank(spec, name));
    flexcrank::simbody::TransientOptions o;
    o.t_end = T;
    o.dt = T / 100;
    for (auto _ : st) {
      const flexcrank::simbody::TransientRun r = flexcrank::simbody::run_transient(m, m.initial_state(), o);
      if (r.status != flexcrank::simbody::CorotationalRun::Status::ok) {
        st.SkipWithError(r.message.c_str());
        return;
      }
      steps += r.stats.steps;
    }
  }
  st.counters["steps/period"] = static_cast<double>(steps) / static_cast<double>(st.iterations());
}
BENCHMARK_CAPTURE(BM_SliderCrankFirstTurn, seed_planar, "fung_chen_1997", true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SliderCrankFirstTurn, seed_corotational, "fung_chen_1997", false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SliderCrankFirstTurn, compressor_planar, "fung_chen_1997_compressor", true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SliderCrankFirstTurn, compressor_corotational, "fung_chen_1997_compressor", false)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
