#pragma once
// Shared by the Simbody tests: the seed's model with changes, a CPodes run
// that visits sample times, and the bundled flexible four-bar with 2-node
// elements.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Simbody.h>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/simbody/integrators.h"
#include "flexcrank/simbody/slider_crank_system.h"
#include "support/bundled_models.h"
#include "support/corotational_slider_crank.h"

namespace flexcrank::simbody::testing {

using flexcrank::testing::seed;

/// Integrates sys from its initial state with CPodes (BDF, Newton) at the
/// given accuracy and calls visit(state realized through Acceleration) at
/// t = t0 + i (t1 - t0) / samples, i = 0..samples (visit_times).
inline void visit_samples(const SliderCrankSystem& sys, double accuracy, double t0, double t1, int samples,
                          const std::function<void(const SimTK::State&)>& visit) {
  std::vector<double> times;
  for (int i = 0; i <= samples; ++i) times.push_back(t0 + (t1 - t0) * i / samples);
  visit_times(sys.system(), sys.rest_state(), times, accuracy, visit);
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
