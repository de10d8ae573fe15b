#pragma once
/// @file
/// A start state of the corotational slider-crank on plain numbers, and its
/// text file, so that a transient can start from any deformed state with
/// any velocities (the rigid start, rest_state(t), stays the default).
///
/// The file (docs/model.md, "State file"): lines of comma-separated fields,
/// `#` starts a comment, SI units, positions and velocities in Ground:
///
///     flexcrank-corotational-state,1
///     t,<time>
///     crank,<theta>,<omega>
///     node,<i>,<x>,<y>,<angle>,<vx>,<vy>,<angular_velocity>   (i = 0 .. nodes - 1, each once)
///     slider,<x>,<v>                                           (only with a slider body)
///
/// Node angles are the section's (the body's x axis, the beam's tangent when
/// undeformed). Node 0 sits on the crank pin: its position and velocity
/// follow the crank and are checked, not set.

#include <string>
#include <vector>

#include <Simbody.h>

#include "flexcrank/fe/corotational_element.h"
#include "flexcrank/simbody/corotational_slider_crank.h"

namespace flexcrank::simbody {

struct CorotationalStart {
  double t = 0;                       ///< [s]
  double theta = 0, omega = 0;        ///< crank angle [rad] and speed [rad/s]
  std::vector<fe::PlanarNode> nodes;  ///< every node of the rod, from A
  bool has_slider = false;
  double slider_x = 0, slider_v = 0;  ///< with a slider body [m], [m/s]
};

/// The start state of s (realized through Velocity).
CorotationalStart start_of(const CorotationalSliderCrank& m, const SimTK::State& s);

/// The state of m that `start` describes, realized through Velocity. Its
/// node count and slider must match m, node 0 must be at the crank pin,
/// node B on the slider axis and the slider at B's x (each to 1e-9 m, and
/// their speeds to 1e-6 m/s; a prescribed crank turns at Omega).
/// @throws model::InputError naming what does not fit and by how much.
SimTK::State state_from(const CorotationalSliderCrank& m, const CorotationalStart& start);

/// The file's text (17 significant digits).
std::string format_start(const CorotationalStart& start);
/// Parses the file's text; `source` names it in messages.
/// @throws model::InputError "source: line N: ..." for anything malformed.
CorotationalStart parse_start(const std::string& text, const std::string& source);

}  // namespace flexcrank::simbody
