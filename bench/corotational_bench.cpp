// Cost per simulated period: the slider-crank on the corotational beam
// (the planar mechanism that `flexcrank corotational` runs) against the
// prescribed-frame node-body representation, equal element count and
// CPodes accuracy, default model at 100 rad/s (prescribed crank, no load:
// the case both can run). Periods 2 and 3 from the rigid start are
// timed (the first carries the start-up transient).
//   ./build/bin/bench_corotational
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/integrators.h"
#include "flexcrank/simbody/node_body_slider_crank.h"
#include "flexcrank/simbody/planar_slider_crank.h"

namespace {

struct Cost {
  double cpu_per_period;
  long steps;
};

Cost run(const SimTK::MultibodySystem& sys, const SimTK::State& s0, double accuracy, double T) {
  const std::unique_ptr<SimTK::CPodesIntegrator> cpodes = flexcrank::simbody::make_cpodes(sys, accuracy);
  SimTK::CPodesIntegrator& integ = *cpodes;
  integ.setInternalStepLimit(1000000);
  SimTK::TimeStepper ts(sys, integ);
  ts.initialize(s0);
  ts.stepTo(T);
  const long steps0 = integ.getNumStepsTaken();
  const std::clock_t c0 = std::clock();
  ts.stepTo(3 * T);
  return {double(std::clock() - c0) / CLOCKS_PER_SEC / 2, integ.getNumStepsTaken() - steps0};
}

}  // namespace

int main() {
  using namespace flexcrank;
  std::printf("%4s %9s %22s %22s %8s\n", "n", "accuracy", "corotational s/period", "node-body s/period", "ratio");
  for (int n : {4, 8, 16}) {
    for (double acc : {1e-6, 1e-8}) {
      model::MechanismSpec s = model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
      s.elements = n;
      s.mass = fe::MassModel::lumped;
      s.rayleigh_alpha = 0;  // the corotational beam has stiffness-proportional damping only
      s.geometric_stiffness = true;
      // 2-node elements: the node-body model's lumped masses.
      const simbody::PlanarSliderCrank corot(model::planar_slider_crank(s, "slider_crank", true));
      const mechanism::PeriodicModel pm = model::make_periodic_model(s);
      const simbody::NodeBodySliderCrank nb(pm, s.Omega);
      const double T = 2 * SimTK::Pi / s.Omega;
      const Cost a = run(corot.system(), corot.initial_state(), acc, T);
      const Cost b = run(nb.system(), nb.initial_state(), acc, T);
      std::printf("%4d %9.0e %12.4f (%5ld st) %12.4f (%5ld st) %8.2f\n", n, acc, a.cpu_per_period, a.steps / 2,
                  b.cpu_per_period, b.steps / 2, a.cpu_per_period / b.cpu_per_period);
    }
  }
}
