#pragma once
// Shared by the Simbody tests: the seed's model with changes, a CPodes run
// that visits sample times, and the bundled flexible four-bar with 2-node
// elements.
#include <functional>
#include <memory>
#include <string>

#include <Simbody.h>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/integrators.h"
#include "flexcrank/simbody/slider_crank_system.h"
#include "support/bundled_models.h"

namespace flexcrank::simbody::testing {

using flexcrank::testing::seed;

/// Integrates sys from its initial state with CPodes (BDF, Newton) at the
/// given accuracy and calls visit(state realized through Acceleration) at
/// t = t0 + i (t1 - t0) / samples, i = 0..samples.
inline void visit_samples(const SliderCrankSystem& sys, double accuracy, double t0, double t1, int samples,
                          const std::function<void(const SimTK::State&)>& visit) {
  const std::unique_ptr<SimTK::CPodesIntegrator> cpodes = flexcrank::simbody::make_cpodes(sys.system(), accuracy);
  SimTK::CPodesIntegrator& integ = *cpodes;
  integ.setInternalStepLimit(1000000);
  SimTK::TimeStepper ts(sys.system(), integ);
  ts.initialize(sys.rest_state());
  for (int i = 0; i <= samples; ++i) {
    const double t = t0 + (t1 - t0) * i / samples;
    if (t > 0) ts.stepTo(t);
    SimTK::State s = integ.getState();
    sys.system().realize(s, SimTK::Stage::Acceleration);
    visit(s);
  }
}

/// models/four_bar_flexible.urdf with its coupler as `elements` 2-node
/// elements.
inline model::PlanarMechanismSpec two_node_four_bar(int elements) {
  model::PlanarMechanismSpec spec =
      model::load_planar_mechanism(std::string(FLEXCRANK_MODELS_DIR) + "/four_bar_flexible.urdf");
  for (model::PlanarLink& l : spec.links) {
    l.beam.elements = elements;
    l.beam.two_node = true;
  }
  return spec;
}

}  // namespace flexcrank::simbody::testing
