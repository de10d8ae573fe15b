// A planar mechanism's state file record (model::MechanismState) from and
// to a Simbody state (PlanarMechanism::state_record, state_from).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/simbody/planar_mechanism.h"

namespace flexcrank::simbody {

using model::InputError;
using model::MechanismState;
using model::PlanarJointKind;
using SimTK::State;

namespace {

// A start's positions fit to this fraction of the mechanism's size, its
// angles to this many radians; speeds to kSpeedTolerance of the same per
// second. Written with 17 digits, a state the program saved is off by
// rounding only.
constexpr double kPositionTolerance = 1e-9, kSpeedTolerance = 1e-6;

// The tolerance to 3 digits (a fraction of the size need not be round).
std::string three_digits(double v) {
  std::ostringstream os;
  os << std::setprecision(3) << v;
  return os.str();
}

void require_near(double got, double want, double tolerance, const std::string& what) {
  if (!(std::abs(got - want) <= tolerance)) {
    throw InputError("start state: " + what + " is off by " + model::format_number(got - want) + " (tolerance " +
                     three_digits(tolerance) + ")");
  }
}

const MechanismState::Joint* find_joint(const MechanismState& r, const std::string& name) {
  for (const MechanismState::Joint& j : r.joints) {
    if (j.name == name) return &j;
  }
  return nullptr;
}

const MechanismState::Beam* find_beam(const MechanismState& r, const std::string& link) {
  for (const MechanismState::Beam& b : r.beams) {
    if (b.link == link) return &b;
  }
  return nullptr;
}

// Refuses a record joint that is not a tree joint with a state, and a
// flexible link's record for another link.
void check_names(const model::PlanarMechanismSpec& spec, const MechanismState& r) {
  for (const MechanismState::Joint& j : r.joints) {
    const auto it = std::find_if(spec.joints.begin(), spec.joints.end(),
                                 [&](const model::PlanarJoint& J) { return J.name == j.name; });
    if (it == spec.joints.end()) {
      const bool loop = std::any_of(spec.loops.begin(), spec.loops.end(),
                                    [&](const model::PlanarLoop& l) { return l.name == j.name; });
      throw InputError("start state: joint '" + j.name + "' " +
                       (loop ? "is a loop joint (its state follows the tree's)" : "is not in " + spec.source));
    }
    if (it->kind == PlanarJointKind::weld) throw InputError("start state: joint '" + j.name + "' is a weld (no state)");
  }
  for (const MechanismState::Beam& b : r.beams) {
    const auto it = std::find_if(spec.links.begin(), spec.links.end(),
                                 [&](const model::PlanarLink& l) { return l.name == b.link; });
    if (it == spec.links.end() || !it->flexible) {
      throw InputError("start state: nodes of link '" + b.link + "', " +
                       (it == spec.links.end() ? "which is not in " + spec.source : "which is not flexible"));
    }
  }
}

}  // namespace

MechanismState PlanarMechanism::state_record(const State& s) const {
  system_.realize(s, SimTK::Stage::Velocity);
  MechanismState r;
  r.t = s.getTime();
  for (size_t j = 0; j < spec_.joints.size(); ++j) {
    if (spec_.joints[j].kind != PlanarJointKind::weld) r.joints.push_back({spec_.joints[j].name, q(s, j), u(s, j)});
  }
  for (size_t k = 0; k < beams_.size(); ++k)
    r.beams.push_back({spec_.links[beam_links_[k]].name, beams_[k]->planar_nodes(s)});
  return r;
}

void PlanarMechanism::set_joints(State& s, const MechanismState& r) const {
  for (size_t j = 0; j < spec_.joints.size(); ++j) {
    const model::PlanarJoint& J = spec_.joints[j];
    if (J.kind == PlanarJointKind::weld) continue;
    const MechanismState::Joint* given = find_joint(r, J.name);
    if (given == nullptr) throw InputError("start state: joint '" + J.name + "' missing");
    if (static_cast<int>(j) == drive_joint_ && prescribed()) {
      require_near(given->u, spec_.drive.speed, 1e-12 * std::abs(spec_.drive.speed),
                   "joint '" + J.name + "''s speed (its drive's)");
    }
    joint_bodies_[j].setOneQ(s, 0, given->q);
    joint_bodies_[j].setOneU(s, 0, given->u);
  }
}

void PlanarMechanism::set_nodes(State& s, const MechanismState& r) const {
  for (size_t k = 0; k < beams_.size(); ++k) {
    const std::string& link = spec_.links[beam_links_[k]].name;
    const CorotationalBeam& b = *beams_[k];
    const MechanismState::Beam* given = find_beam(r, link);
    const std::string has = std::to_string(b.nodes()) + " nodes (" + std::to_string(b.layout().elements) + " " +
                            fe::element_name(b.element_kind()) + " elements)";
    if (given == nullptr)
      throw InputError("start state: flexible link '" + link + "' missing (its beam has " + has + ")");
    if (static_cast<int>(given->nodes.size()) != b.nodes()) {
      throw InputError("start state: flexible link '" + link + "' has " + std::to_string(given->nodes.size()) +
                       " nodes, its beam " + has);
    }
    // Node 0 follows its joint (checked in check_closed).
    for (int i = 1; i < b.nodes(); ++i) b.set_node_state(s, i, given->nodes[static_cast<size_t>(i)]);
  }
}

void PlanarMechanism::check_closed(const State& s, const MechanismState& r) const {
  const double at = kPositionTolerance * spec_.size, v = kSpeedTolerance * spec_.size;
  for (size_t k = 0; k < beams_.size(); ++k) {
    const std::string link = "flexible link '" + spec_.links[beam_links_[k]].name + "''s node 0 ";
    const fe::PlanarNode want = beams_[k]->planar_nodes(s).front(),
                         got = find_beam(r, spec_.links[beam_links_[k]].name)->nodes.front();
    require_near(got.x, want.x, at, link + "x (at its joint)");
    require_near(got.y, want.y, at, link + "y (at its joint)");
    require_near(std::remainder(got.angle - want.angle, 2 * M_PI), 0, kPositionTolerance, link + "angle (its joint's)");
    require_near(got.vx, want.vx, v, link + "vx (its joint's)");
    require_near(got.vy, want.vy, v, link + "vy (its joint's)");
    require_near(got.angular_velocity, want.angular_velocity, kSpeedTolerance, link + "angular velocity (its joint's)");
  }
  const std::vector<double> residual = loop_residuals(s);
  for (size_t i = 0; i < loops_.size(); ++i) {
    if (mobilized_loops_[i]) {
      // The tip was set on its line (set_node_state): the file's tip must
      // have been there, at the line's speed.
      const std::string& link = spec_.loops[i].link2;
      const fe::PlanarNode want = beams_[beam_of(link_index(link))]->planar_nodes(s).back(),
                           got = find_beam(r, link)->nodes.back();
      const std::string name = "loop_joint '" + spec_.loops[i].name + "''s ";
      require_near(std::hypot(got.x - want.x, got.y - want.y), 0, at, name + "closure");
      require_near(std::hypot(got.vx - want.vx, got.vy - want.vy), 0, v, name + "velocity error");
      continue;
    }
    require_near(residual[i], 0, at, "loop_joint '" + spec_.loops[i].name + "''s closure");
    double sum = 0;
    for (const SimTK::Constraint& c : loops_[i]) sum += c.getVelocityErrorsAsVector(s).normSqr();
    require_near(std::sqrt(sum), 0, v, "loop_joint '" + spec_.loops[i].name + "''s velocity error");
  }
}

State PlanarMechanism::state_from(const MechanismState& r) const {
  check_names(spec_, r);
  State s = system_.getDefaultState();
  s.updTime() = r.t;
  set_joints(s, r);
  system_.realize(s, SimTK::Stage::Velocity);
  set_nodes(s, r);
  system_.prescribeU(s);
  system_.realize(s, SimTK::Stage::Velocity);
  check_closed(s, r);
  system_.realize(s, SimTK::Stage::Acceleration);
  return s;
}

}  // namespace flexcrank::simbody
