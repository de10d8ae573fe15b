#pragma once
/// @file
/// A start state of a flexible slider-crank (model/state_file.h, the
/// state file's numbers) from and to a Simbody state. Node 0 sits on the
/// crank pin: its position and velocity follow the crank and are checked,
/// not set.

#include <Simbody.h>

#include "flexcrank/model/state_file.h"
#include "flexcrank/simbody/flexible_slider_crank.h"

namespace flexcrank::simbody {

using model::CorotationalStart;

/// The start state of s (realized through Velocity).
CorotationalStart start_of(const FlexibleSliderCrank& m, const SimTK::State& s);

/// The state of m that `start` describes, realized through Velocity. Its
/// node count and slider must match m, node 0 must be at the crank pin,
/// node B on the slider axis and the slider at B's x (each to 1e-9 m, and
/// their speeds to 1e-6 m/s; a prescribed crank turns at Omega).
/// @throws model::InputError naming what does not fit and by how much.
SimTK::State state_from(const FlexibleSliderCrank& m, const CorotationalStart& start);

}  // namespace flexcrank::simbody
