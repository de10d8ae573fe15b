#pragma once
/// @file
/// The corotational mechanism's state file, on plain numbers: a start state
/// (time, crank angle and speed, every node of the rod, the slider) and its
/// text, so that a transient can start from any deformed state with any
/// velocities (simbody/corotational_start.h turns it into a Simbody state).
///
/// The file (docs/model.md, "Transients and the state file"): lines of
/// comma-separated fields, `#` starts a comment, SI units, positions and
/// velocities in Ground:
///
///     flexcrank-corotational-state,1
///     t,<time>
///     crank,<theta>,<omega>
///     node,<i>,<x>,<y>,<angle>,<vx>,<vy>,<angular_velocity>   (i = 0 .. nodes - 1, each once)
///     slider,<x>,<v>                                           (only with a slider body)
///
/// Node angles are the section's (the body's x axis, the beam's tangent when
/// undeformed).

#include <string>
#include <vector>

#include "flexcrank/fe/corotational_element.h"

namespace flexcrank::model {

struct CorotationalStart {
  double t = 0;                       ///< [s]
  double theta = 0, omega = 0;        ///< crank angle [rad] and speed [rad/s]
  std::vector<fe::PlanarNode> nodes;  ///< every node of the rod, from A
  bool has_slider = false;
  double slider_x = 0, slider_v = 0;  ///< with a slider body [m], [m/s]
};

/// The file's text (17 significant digits).
std::string format_start(const CorotationalStart& start);
/// Parses the file's text; `source` names it in messages.
/// @throws InputError "source: line N: ..." (one line) for anything malformed.
CorotationalStart parse_start(const std::string& text, const std::string& source);

}  // namespace flexcrank::model
