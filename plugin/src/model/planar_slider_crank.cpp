// A slider-crank model file (the seed's format, MechanismSpec) as a planar
// mechanism: docs/mechanism_file.md, "The slider-crank of `corotational` in
// this format".
#include <cmath>
#include <string>

#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/model/planar_mechanism.h"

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

}  // namespace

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
