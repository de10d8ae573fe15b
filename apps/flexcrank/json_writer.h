#pragma once
// The JSON pieces several subcommands print (keys documented in the README).

#include <nlohmann/json.hpp>

#include "flexcrank/hb/periodic_solution.h"
#include "flexcrank/hb/target_error.h"
#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::cli {

using Json = nlohmann::ordered_json;

/// Every resolved model parameter, SI.
Json model_json(const model::MechanismSpec& spec);
Json solution_json(const hb::PeriodicSolution& solution);  // {"rows", "values"}
Json amplitude_json(const hb::PeriodicSolution& solution);
/// The keys dofs, coefficients, amplitude and derived of a steady state;
/// derived also carries max_slope_rad, the rod's largest slope.
void add_steady_state_json(Json& j, const hb::PeriodicSolution& x, const hb::PeriodicSolution& derived,
                           double max_slope);
/// What --target-error chose (key "target_error").
Json target_json(double tolerance, const hb::TargetChoice& choice);

}  // namespace flexcrank::cli
