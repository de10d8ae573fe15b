#pragma once
// The bundled model files (models/), for the tests: loaded and validated as
// the tool loads them.

#include <fstream>
#include <iterator>
#include <string>

#include "flexcrank/model/model_loader.h"

namespace flexcrank::testing {

/// models/<file>, loaded and validated.
inline model::MechanismSpec bundled(const std::string& file = "fung_chen_1997.urdf") {
  return model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/" + file);
}

/// models/<name>.urdf's text, for a test that edits it before parsing.
inline std::string bundled_text(const std::string& name) {
  std::ifstream file(std::string(FLEXCRANK_MODELS_DIR) + "/" + name + ".urdf");
  return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

/// `spec` with the light damping of the peer's comparison (and of the
/// fixed-step methods' tests): beta_R = 2e-5 s, no alpha.
inline model::MechanismSpec lightly_damped(model::MechanismSpec spec) {
  spec.rayleigh_alpha = 0;
  spec.rayleigh_beta = 2e-5;
  return spec;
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
