#include "target_error_options.h"

#include <sstream>

namespace flexcrank::cli {

double parse_target_error(const std::string& text) {
  const double tolerance = parse_double("--target-error", text);
  if (!(tolerance >= 1e-12 && tolerance <= 0.1)) {
    throw model::InputError("option --target-error: expected a number in [1e-12, 0.1], got '" + text + "'");
  }
  return tolerance;
}

hb::TargetChoice apply_target_error(double tolerance, const std::vector<std::string>& given, model::MechanismSpec& spec,
                                    mechanism::Kinematics kinematics, const std::vector<double>& omegas,
                                    const std::vector<double>& lambdas, const std::vector<fe::BoundaryCondition>& bcs) {
  if (!given.empty()) {
    std::string list;
    for (size_t i = 0; i < given.size(); ++i) {
      list += (i == 0 ? "" : i + 1 == given.size() ? " and " : ", ") + given[i];
    }
    throw model::InputError("option --target-error conflicts with " + list + ": it chooses them");
  }
  spec.modes = 0;
  spec.quasi_static_above = 0;
  const mechanism::PeriodicModel base = model::make_periodic_model(spec);
  const hb::TargetChoice c = hb::choose_for_target_error(
      model::make_section(spec), hb::target_cases(base.kinematics(), base.options(), omegas, lambdas, bcs), kinematics,
      tolerance);
  if (!c.met) {
    std::ostringstream os;
    os << "option --target-error: " << tolerance << " is out of reach with up to 64 elements (estimated "
       << c.discretization_error << " at 64)";
    throw model::InputError(os.str());
  }
  spec.elements = c.elements;
  spec.modes = c.modes;
  return c;
}

std::vector<std::string> hb_choices_given(const CommonOptions& common, const HbOptions& hb) {
  std::vector<std::string> given;
  if (!common.elements.empty()) given.push_back("--elements");
  if (!hb.harmonics.empty()) given.push_back("--harmonics");
  if (!common.modes.empty()) given.push_back("--modes");
  if (!common.quasi_static.empty()) given.push_back("--quasi-static");
  return given;
}

void print_target(std::ostream& os, double tolerance, const hb::TargetChoice& choice, bool harmonics) {
  os << "Target error " << tolerance << ": n = " << choice.elements << " elements, ";
  if (harmonics) os << "H = " << choice.harmonics << ", ";
  os << (choice.modes > 0 ? std::to_string(choice.modes) + " modes" : std::string("no reduction")) << " ("
     << choice.coordinates << " coordinates; estimated discretisation " << choice.discretization_error << ", order "
     << choice.order << "; reduction " << choice.reduction_error;
  if (harmonics) os << "; truncation " << choice.truncation_error;
  os << ")\n";
}

}  // namespace flexcrank::cli
