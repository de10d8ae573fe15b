// A slider-crank model file (the seed's format, MechanismSpec) as a planar
// mechanism: docs/mechanism_file.md, "The slider-crank of `corotational` in
// this format".
#include <cmath>
#include <string>

#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/model/planar_mechanism.h"
#include "flexcrank/model/state_file.h"

namespace flexcrank::model {
namespace {

PlanarLink rigid(const std::string& name, double mass, double izz) {
  PlanarLink l;
  l.name = name;
  l.mass = mass;
  l.izz = izz;
  l.massless = mass == 0 && izz == 0;
  return l;
}

PlanarLink rod(const MechanismSpec& s, bool two_node) {
  PlanarBeam b;
  b.length = s.L;
  b.elements = s.elements;
  b.E = s.E;
  b.nu = s.nu;
  b.kappa = s.kappa;
  b.rho = s.rho;
  b.A = s.A;
  b.I = s.I;
  b.rayleigh_beta = s.rayleigh_beta;
  b.rayleigh_alpha = s.rayleigh_alpha;
  b.two_node = two_node;
  PlanarLink l;
  l.name = "rod";
  make_flexible(l, b);
  return l;
}

PlanarJoint joint(const std::string& name, PlanarJointKind kind, const std::string& parent, const std::string& child,
                  double x) {
  PlanarJoint j;
  j.name = name;
  j.kind = kind;
  j.parent = parent;
  j.child = child;
  j.x = x;
  return j;
}

// The piston's loads on its guide: the gas table (towards the crank, so
// negated along +x) by the crank's angle, and the Coulomb friction
// proportional to the guide's normal force.
void piston_loads(const MechanismSpec& s, PlanarMechanismSpec& p) {
  PlanarJoint& guide = p.joints.back();
  guide.friction_coefficient = s.piston.friction;
  guide.friction_speed = s.piston.friction_speed;
  if (s.piston.gas_force.empty()) return;
  PlanarEffortTable t;
  t.joint = guide.name;
  t.by = EffortIndex::angle;
  t.period = 2 * M_PI;
  t.at = s.piston.gas_theta;
  for (double f : s.piston.gas_force) t.effort.push_back(-f);
  p.efforts.push_back(t);
}

// The joint called name of kind `kind` from parent to child, its origin on
// the parent's x axis, unturned, along +x; an InputError naming it
// otherwise.
const PlanarJoint& slider_crank_joint(const PlanarMechanismSpec& p, const std::string& name, PlanarJointKind kind,
                                      const std::string& parent, const std::string& child) {
  const PlanarJoint* j = p.find_joint(name);
  const std::string head = p.source + ": a corotational state needs the slider-crank's joint '" + name + "'";
  if (j == nullptr) throw InputError(head + " (from " + parent + " to " + child + "): it is missing");
  if (j->kind != kind || j->parent != parent || j->child != child) {
    throw InputError(head + " to be a " + (kind == PlanarJointKind::pin ? "pin" : "slider") + " from " + parent +
                     " to " + child);
  }
  if (j->y != 0 || j->yaw != 0 || j->sign != 1 || j->axis_x != 1 || j->axis_y != 0) {
    throw InputError(head + " on the x axis, unturned, along +x");
  }
  return *j;
}

}  // namespace

SliderCrankJoints slider_crank_joints(const PlanarMechanismSpec& p) {
  SliderCrankJoints k;
  if (slider_crank_joint(p, "crank_drive", PlanarJointKind::pin, p.root, "crank").x != 0) {
    throw InputError(p.source + ": a corotational state needs the slider-crank's joint 'crank_drive' at the origin");
  }
  k.r = slider_crank_joint(p, "crank_pin", PlanarJointKind::pin, "crank", "rod").x;
  const PlanarLink* rod = p.find_link("rod");
  if (rod == nullptr || !rod->flexible) {
    throw InputError(p.source + ": a corotational state needs the slider-crank's flexible link 'rod'");
  }
  k.has_slider = p.find_joint("slider_guide") != nullptr;
  if (k.has_slider) k.x_guide = slider_crank_joint(p, "slider_guide", PlanarJointKind::slider, p.root, "slider").x;
  return k;
}

MechanismState slider_crank_state(const CorotationalStart& c, const PlanarMechanismSpec& p) {
  const SliderCrankJoints k = slider_crank_joints(p);
  if (c.has_slider != k.has_slider) {
    throw InputError(k.has_slider ? "start state: slider missing (" + p.source + " has a slider body)"
                                  : "start state: a slider, which " + p.source + " has not");
  }
  if (c.nodes.empty()) throw InputError("start state: no rod nodes");
  MechanismState m;
  m.t = c.t;
  m.joints.push_back({"crank_drive", c.theta, c.omega});
  m.joints.push_back({"crank_pin", c.nodes.front().angle - c.theta, c.nodes.front().angular_velocity - c.omega});
  if (k.has_slider) m.joints.push_back({"slider_guide", c.slider_x - k.x_guide, c.slider_v});
  m.beams.push_back({"rod", c.nodes});
  return m;
}

CorotationalStart corotational_start(const MechanismState& m, const PlanarMechanismSpec& p) {
  const SliderCrankJoints k = slider_crank_joints(p);
  auto joint = [&](const std::string& name) {
    for (const MechanismState::Joint& j : m.joints) {
      if (j.name == name) return j;
    }
    throw InputError("start state: joint '" + name + "' missing");
  };
  CorotationalStart c;
  c.t = m.t;
  const MechanismState::Joint crank = joint("crank_drive");
  c.theta = crank.q;
  c.omega = crank.u;
  for (const MechanismState::Beam& b : m.beams) {
    if (b.link == "rod") c.nodes = b.nodes;
  }
  if (c.nodes.empty()) throw InputError("start state: flexible link 'rod' missing");
  c.has_slider = k.has_slider;
  if (k.has_slider) {
    const MechanismState::Joint guide = joint("slider_guide");
    c.slider_x = guide.q + k.x_guide;
    c.slider_v = guide.u;
  }
  return c;
}

PlanarMechanismSpec planar_slider_crank(const MechanismSpec& s, const std::string& name, bool two_node) {
  if (s.bc != fe::BoundaryCondition::slider) {
    throw InputError(s.source + ": the corotational mechanism has the slider end only (got boundary pinned)");
  }
  const bool piston = s.slider_mass > 0;
  if (!piston && (!s.piston.gas_force.empty() || s.piston.friction > 0)) {
    throw InputError(s.source +
                     ": <piston_load> on a massless slider: as a planar mechanism its gas force and friction act on "
                     "the slider's guide, which needs the slider's mass");
  }
  PlanarMechanismSpec p;
  p.source = s.source;
  p.name = name;
  p.root = "world";
  // A flywheel: a disc of the crank's radius about the pivot (its mass
  // moves no coordinate; only the pivot's reaction carries its weight).
  const double J = s.motor.torque_driven ? s.motor.flywheel_inertia : 0;
  p.links = {rigid("world", 0, 0), rigid("crank", J > 0 ? 2 * J / (s.r * s.r) : 0, J), rod(s, two_node)};
  p.joints = {joint("crank_drive", PlanarJointKind::pin, "world", "crank", 0),
              joint("crank_pin", PlanarJointKind::pin, "crank", "rod", s.r)};
  PlanarLoop end;
  end.name = "slider_end";
  end.x2 = s.L;
  end.link2 = "rod";
  if (piston) {
    p.links.push_back(rigid("slider", s.slider_mass, 0));
    p.joints.push_back(joint("slider_guide", PlanarJointKind::slider, "world", "slider", s.r + s.L));
    piston_loads(s, p);
    end.link1 = "slider";
  } else {
    end.kind = PlanarLoopKind::slider;
    end.link1 = "world";
  }
  p.loops = {end};
  p.driven = true;
  p.drive.joint = "crank_drive";
  p.drive.speed = s.Omega;
  if (s.motor.torque_driven) {
    p.drive.kind = PlanarDriveKind::motor;
    p.drive.stall_effort = s.motor.stall_torque;
    p.drive.free_speed = s.motor.free_speed;
  }
  p.gravity = s.gravity;
  p.g = s.g;
  p.size = s.r + s.L;
  p.ignored = ignored_by_corotational(s);
  return p;
}

}  // namespace flexcrank::model
