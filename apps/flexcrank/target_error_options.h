#pragma once
// --target-error (hb, sweep, simulate): the cheapest model meeting an error
// budget (hb::choose_for_target_error), applied to the spec.

#include <ostream>
#include <string>
#include <vector>

#include "flexcrank/hb/target_error.h"
#include "flexcrank/model/mechanism_spec.h"
#include "options.h"

namespace flexcrank::cli {

/// Refuses what --target-error conflicts with (`given`: the options it
/// chooses that were given), chooses the cheapest model meeting `tolerance`
/// (parse_target_error) at every
/// speed in `omegas`, crank ratio in `lambdas` and end in `bcs` (empty: the
/// spec's) and applies its elements and modes to spec.
hb::TargetChoice apply_target_error(double tolerance, const std::vector<std::string>& given, model::MechanismSpec& spec,
                                    mechanism::Kinematics kinematics, const std::vector<double>& omegas,
                                    const std::vector<double>& lambdas, const std::vector<fe::BoundaryCondition>& bcs);
/// The tolerance of --target-error TEXT, in [1e-12, 0.1].
double parse_target_error(const std::string& text);

/// The options --target-error chooses for hb and sweep that were given.
std::vector<std::string> hb_choices_given(const CommonOptions& common, const HbOptions& hb);

/// One line (or two) saying what was chosen; `harmonics`: H is part of it.
void print_target(std::ostream& os, double tolerance, const hb::TargetChoice& choice, bool harmonics);

}  // namespace flexcrank::cli
