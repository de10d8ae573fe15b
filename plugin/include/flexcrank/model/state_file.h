#pragma once
/// @file
/// The state files, on plain numbers: a start state and its text, so that a
/// run can start from any deformed state with any velocities. The
/// corotational slider-crank's (time, crank angle and speed, every node of
/// the rod, the slider; simbody/corotational_start.h turns it into a Simbody
/// state), and any planar mechanism's (MechanismState below;
/// simbody::PlanarMechanism::state_from).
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

/// Whether the text's first line that is not blank or a comment is the
/// corotational state file's header (else it is taken for a mechanism's).
bool is_corotational_state(const std::string& text);

/// Any planar mechanism's state (docs/mechanism_file.md, "State files"): the
/// same conventions, joints and flexible links by their names in the model
/// file:
///
///     flexcrank-mechanism-state,1
///     t,<time>
///     joint,<name>,<q>,<u>        (every tree joint but a weld, each once)
///     node,<link>,<i>,<x>,<y>,<angle>,<vx>,<vy>,<angular_velocity>
///                                 (every flexible link's nodes 0 .. n - 1)
///
/// A joint's q is a pin's angle about its axis [rad] or a slider's travel
/// [m] (PlanarMechanism::q), u its rate.
struct MechanismState {
  double t = 0;  ///< [s]
  struct Joint {
    std::string name;
    double q = 0, u = 0;
  };
  std::vector<Joint> joints;  ///< in the file's order
  struct Beam {
    std::string link;
    std::vector<fe::PlanarNode> nodes;  ///< from node 0, at the parent joint
  };
  std::vector<Beam> beams;  ///< in the order of their first node record
};

/// Whether a joint's or link's name can stand in a state file: not empty,
/// no comma, '#' or control character, no blank at either end.
bool state_file_name(const std::string& name);
/// The file's text (17 significant digits).
/// @throws InputError for a name state_file_name refuses.
std::string format_mechanism_state(const MechanismState& state);
/// Parses the file's text; `source` names it in messages.
/// @throws InputError "source: line N: ..." (one line) for anything
/// malformed: a joint twice, a link's node missing or twice, a link with
/// fewer than 2 nodes.
MechanismState parse_mechanism_state(const std::string& text, const std::string& source);

}  // namespace flexcrank::model
