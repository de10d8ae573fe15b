#pragma once
// The bundled model files (models/), for the tests: loaded and validated as
// the tool loads them.

#include <string>

#include "flexcrank/model/model_loader.h"

namespace flexcrank::testing {

/// models/<file>, loaded and validated.
inline model::MechanismSpec bundled(const std::string& file = "fung_chen_1997.urdf") {
  return model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/" + file);
}

/// The seed's mechanism (models/fung_chen_1997.urdf) with another mass
/// model, end condition and crank ratio lambda = r / L (the crank changes).
inline model::MechanismSpec seed(fe::MassModel mass, fe::BoundaryCondition bc, double lambda) {
  model::MechanismSpec s = bundled();
  s.mass = mass;
  s.bc = bc;
  s.r = lambda * s.L;
  return s;
}

}  // namespace flexcrank::testing
