#include "json_writer.h"

#include "flexcrank/fe/beam_section.h"

namespace flexcrank::cli {

Json model_json(const model::MechanismSpec& s) {
  const fe::BeamSection section = model::make_section(s);
  Json j;
  j["source"] = s.source;
  j["rod_length_m"] = s.L;
  j["crank_length_m"] = s.r;
  j["lambda"] = s.lambda();
  j["omega_rad_s"] = s.Omega;
  j["youngs_modulus_pa"] = s.E;
  j["poisson_ratio"] = s.nu;
  j["shear_modulus_pa"] = section.G();
  j["shear_coefficient"] = s.kappa;
  j["density_kg_m3"] = s.rho;
  j["area_m2"] = s.A;
  j["second_moment_m4"] = s.I;
  j["elements"] = s.elements;
  j["modes"] = s.modes;
  j["quasi_static_above_rad_s"] = s.quasi_static_above;
  j["rayleigh_alpha_1_s"] = s.rayleigh_alpha;
  j["rayleigh_beta_s"] = s.rayleigh_beta;
  j["slider_mass_kg"] = s.slider_mass;
  j["boundary"] = fe::to_string(s.bc);
  j["mass_model"] = fe::to_string(s.mass);
  j["geometric_stiffness"] = s.geometric_stiffness;
  j["shear_deformation"] = s.shear_deformation;
  return j;
}

Json solution_json(const hb::PeriodicSolution& s) {
  Json rows = Json::array(), values = Json::array();
  for (int r = 0; r < s.coefficients.rows(); ++r) {
    rows.push_back(r == 0 ? std::string("c0") : std::string(r % 2 ? "a" : "b") + std::to_string((r + 1) / 2));
    Json row = Json::array();
    for (int c = 0; c < s.coefficients.cols(); ++c) row.push_back(s.coefficients(r, c));
    values.push_back(row);
  }
  return Json{{"rows", rows}, {"values", values}};
}

Json amplitude_json(const hb::PeriodicSolution& s) {
  const Eigen::VectorXd a = s.amplitude();
  Json j;
  for (int i = 0; i < s.size(); ++i) j[s.names[static_cast<size_t>(i)]] = a(i);
  return j;
}

void add_steady_state_json(Json& j, const hb::PeriodicSolution& x, const hb::PeriodicSolution& derived,
                           double max_slope) {
  j["dofs"] = x.names;
  j["coefficients"] = solution_json(x);
  j["amplitude"] = amplitude_json(x);
  j["derived"] = Json{{"dofs", derived.names},
                      {"coefficients", solution_json(derived)},
                      {"amplitude", amplitude_json(derived)},
                      {"max_slope_rad", max_slope}};
}

Json target_json(double tolerance, const hb::TargetChoice& choice) {
  return Json{{"requested", tolerance},
              {"elements", choice.elements},
              {"harmonics", choice.harmonics},
              {"modes", choice.modes},
              {"coordinates", choice.coordinates},
              {"discretization_estimate", choice.discretization_error},
              {"reduction_error", choice.reduction_error},
              {"truncation_estimate", choice.truncation_error},
              {"convergence_order", choice.order}};
}

}  // namespace flexcrank::cli
