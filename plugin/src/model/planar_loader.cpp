// The model file of any planar mechanism of rigid links: the decisions of
// docs/mechanism_file.md, one reader per element.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <stdexcept>

#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"
#include "urdf_document.h"
#include "xml_reader.h"

namespace flexcrank::model {

const PlanarLink* PlanarMechanismSpec::find_link(const std::string& n) const {
  for (const PlanarLink& l : links)
    if (l.name == n) return &l;
  return nullptr;
}

double PlanarEffortTable::value(double x) const {
  if (at.empty()) return 0;
  if (at.size() == 1) return effort[0];
  const double p = period;
  const double y = x - p * std::floor(x / p);  // [0, period)
  // Segment [at[i], at[i+1]], the last one wrapping to at[0] + period.
  const size_t n = at.size();
  size_t i = static_cast<size_t>(std::upper_bound(at.begin(), at.end(), y) - at.begin());
  i = (i + n - 1) % n;  // at[i] <= y (or y < at[0]: the wrap segment)
  const double a = at[i], b = i + 1 < n ? at[i + 1] : at[0] + p;
  const double yy = y < a ? y + p : y;
  return effort[i] + (effort[(i + 1) % n] - effort[i]) * (yy - a) / (b - a);
}

namespace {

// What joins a link at a point (a flexible link: at one end).
struct Attachment {
  std::string what;  // "joint 'x'" or "loop_joint 'y'"
  size_t other;      // the link at the other side
  bool other_tip;    // a flexible other side: at its tip (else node 0)
  bool pin_or_weld;  // a tree pin or weld, or a pin loop
};

size_t link_at(const PlanarMechanismSpec& s, const std::string& name) {
  const PlanarLink* l = s.find_link(name);
  if (!l) throw InputError(s.source + ": no link named '" + name + "'");
  return static_cast<size_t>(l - s.links.data());
}

// Everything joined to link `l` (for a flexible link, at its tip or at
// node 0), but the tree joint `except`.
std::vector<Attachment> attachments(const PlanarMechanismSpec& s, size_t l, bool tip, size_t except) {
  const PlanarLink& L = s.links[l];
  std::vector<Attachment> out;
  for (size_t k = 0; k < s.joints.size(); ++k) {
    const PlanarJoint& j = s.joints[k];
    const bool pin_or_weld = j.kind != PlanarJointKind::slider;
    if (k == except) continue;
    if (j.parent == L.name && at_tip(L, j.x, j.y) == tip)
      out.push_back({"joint '" + j.name + "'", link_at(s, j.child), false, pin_or_weld});
    if (j.child == L.name && !tip) {
      const size_t p = link_at(s, j.parent);
      out.push_back({"joint '" + j.name + "'", p, at_tip(s.links[p], j.x, j.y), pin_or_weld});
    }
  }
  for (const PlanarLoop& c : s.loops) {
    const bool pin = c.kind == PlanarLoopKind::pin;
    if (c.link1 == L.name && at_tip(L, c.x1, c.y1) == tip) {
      const size_t o = link_at(s, c.link2);
      out.push_back({"loop_joint '" + c.name + "'", o, at_tip(s.links[o], c.x2, c.y2), pin});
    }
    if (c.link2 == L.name && at_tip(L, c.x2, c.y2) == tip) {
      const size_t o = link_at(s, c.link1);
      out.push_back({"loop_joint '" + c.name + "'", o, at_tip(s.links[o], c.x1, c.y1), pin});
    }
  }
  return out;
}

// The group's bodies may accelerate across the guide: its normal force is
// the joint's reaction.
void by_reaction(GuideGroup& g, std::string why) {
  g.by_reaction = true;
  g.beam_ends.clear();
  g.why_reaction = std::move(why);
}

}  // namespace

bool at_tip(const PlanarLink& l, double x, double y) {
  return l.flexible && std::hypot(x, y) > 0.5 * l.beam.length;
}

GuideGroup guide_group(const PlanarMechanismSpec& s, size_t joint, std::string& why) {
  GuideGroup g;
  why.clear();
  const PlanarJoint& J = s.joints[joint];
  if (J.kind != PlanarJointKind::slider) {
    why = "joint '" + J.name + "' is not a slider";
    return g;
  }
  if (J.parent != s.root) {
    why = "its guide is on link '" + J.parent + "', which moves: the guide must be on the root '" + s.root + "'";
    return g;
  }
  const size_t c = link_at(s, J.child);
  g.rigid_child = !s.links[c].flexible;
  const std::vector<Attachment> at = attachments(s, c, false, joint);
  if (!g.rigid_child) {
    g.beam_ends.emplace_back(c, false);
    if (!at.empty()) by_reaction(g, at.front().what + " joins the flexible link's node 0 on the guide");
    return g;
  }
  for (const Attachment& a : at) {
    const PlanarLink& o = s.links[a.other];
    if (!o.flexible || !a.pin_or_weld) {
      by_reaction(g, a.what + " joins " + (o.flexible ? "by a slider" : "rigid link '" + o.name + "'") + " to link '" +
                         s.links[c].name + "' on the guide");
      return g;
    }
    const std::vector<Attachment> more = attachments(s, a.other, a.other_tip, s.joints.size());
    if (more.size() != 1) {
      by_reaction(g, "flexible link '" + o.name + "' has more than link '" + s.links[c].name +
                         "' joined at the end it joins it by");
      return g;
    }
    g.beam_ends.emplace_back(a.other, a.other_tip);
  }
  return g;
}

double time_period(const PlanarMechanismSpec& s, std::string& why) {
  const PlanarJoint* drive = s.driven ? s.find_joint(s.drive.joint) : nullptr;
  if (drive) {
    if (drive->kind != PlanarJointKind::pin) {
      why = "the drive on joint '" + drive->name + "' is a slider, it does not turn";
    } else if (s.drive.kind == PlanarDriveKind::motor) {
      why = "the motor on joint '" + drive->name + "' turns at no fixed speed";
    } else {
      return 2 * M_PI / std::abs(s.drive.speed);
    }
    return 0;
  }
  double period = 0;
  for (const PlanarEffortTable& t : s.efforts) {
    if (period > 0 && t.period != period) {
      why = "its effort tables' periods differ";
      return 0;
    }
    period = t.period;
  }
  if (period == 0) why = "the mechanism has no drive and no effort table by time";
  return period;
}

fe::BeamSection make_section(const PlanarBeam& b) {
  return fe::BeamSection(b.E, b.nu, b.kappa, b.rho, b.A, b.I);
}

void make_flexible(PlanarLink& l, const PlanarBeam& b) {
  l.beam = b;
  l.flexible = true;
  l.massless = false;
  l.mass = b.rho * b.A * b.length;
  l.com_x = b.length / 2;
  l.com_y = 0;
  l.izz = l.mass * b.length * b.length / 12;
}

bool turn_periodic(const PlanarMechanismSpec& s, std::string& why) {
  const PlanarJoint* drive = s.driven ? s.find_joint(s.drive.joint) : nullptr;
  if (!drive || s.drive.kind != PlanarDriveKind::motor || drive->kind != PlanarJointKind::pin) {
    why = drive ? "its drive is not a motor on a pin" : "the mechanism has no drive";
    return false;
  }
  for (const PlanarEffortTable& t : s.efforts) {
    if (t.by == EffortIndex::time) {
      why = "the effort table on joint '" + t.joint + "' is by time, and the motor's turn takes no fixed time";
      return false;
    }
  }
  return true;
}

const PlanarJoint* PlanarMechanismSpec::find_joint(const std::string& n) const {
  for (const PlanarJoint& j : joints)
    if (j.name == n) return &j;
  return nullptr;
}

size_t PlanarMechanismSpec::joint_index(const std::string& n) const {
  const PlanarJoint* j = find_joint(n);
  if (!j) throw std::out_of_range(source + ": no joint '" + n + "'");
  return static_cast<size_t>(j - joints.data());
}

namespace {

// Out-of-plane components below this are rounding (urdfdom stores rpy as a
// quaternion and gives it back through trigonometry).
constexpr double kPlaneTolerance = 1e-12;
// Positions beyond this are refused: no mechanism is this large, and sizes
// built from them must stay finite.
constexpr double kMaxCoordinate = 1e9;

std::string fmt(double v) {
  return format_number(v);
}

std::string triple(double x, double y, double z) {
  return "(" + fmt(x) + " " + fmt(y) + " " + fmt(z) + ")";
}

// Children each element may have; anything else is refused with its line
// (urdfdom would drop it). The contents of these are not read: no effect.
const std::set<std::string> kNoEffect = {"visual", "collision",   "material",         "transmission",
                                         "gazebo", "calibration", "safety_controller"};
const std::map<std::string, std::set<std::string>> kChildren = {
    {"robot", {"link", "joint", "gravity", "loop_joint", "material", "transmission", "gazebo"}},
    {"link", {"inertial", "visual", "collision", "flexible"}},
    {"inertial", {"origin", "mass", "inertia"}},
    {"joint",
     {"origin", "parent", "child", "axis", "limit", "dynamics", "mimic", "calibration", "safety_controller", "drive",
      "effort_table"}},
};
// Extensions of the slider-crank file that come to this loader later.
const std::map<std::string, std::string> kLater = {
    {"piston_load",
     "loads are not read by 'mechanism' yet (use 'corotational' for the slider-crank; here friction "
     "on a guide is <dynamics friction_coefficient>, a gas table an <effort_table by=\"angle\">)"},
};

class PlanarLoader : public XmlReader {
 public:
  explicit PlanarLoader(std::string source) : XmlReader(std::move(source)) {}

  PlanarMechanismSpec parse(const std::string& xml) {
    read_urdf_document(*this, xml, doc_);
    s_.source = source();
    if (const char* n = doc_.robot->Attribute("name")) s_.name = n;
    if (slider_crank_file()) return slider_crank(xml);
    check_elements(doc_.robot);
    s_.root = doc_.urdf->getRoot()->name;
    read_links();
    read_joints(doc_.urdf->getRoot());
    read_drive();
    read_efforts();
    read_gravity();
    read_loops();
    check_flexible_links();
    s_.size = std::max(s_.size, 1e-9);
    return s_;
  }

 private:
  // A file in the seed's format, its errors saying so.
  PlanarMechanismSpec slider_crank(const std::string& xml) const {
    try {
      return planar_slider_crank(parse_model(xml, source()), s_.name);
    } catch (const InputError& e) {
      std::string what = e.what();
      const std::string head = source() + ": ";
      if (what.rfind(head, 0) == 0) what = what.substr(head.size());
      throw InputError(head + "a slider-crank file (its loop_joint is type slider_end): " + what);
    }
  }

  // The seed's format: its closure is <loop_joint type="slider_end">.
  bool slider_crank_file() const {
    for (const TiXmlElement* e = doc_.robot->FirstChildElement("loop_joint"); e;
         e = e->NextSiblingElement("loop_joint")) {
      if (attr(e, "type") && std::string(attr(e, "type")) == "slider_end") return true;
    }
    return false;
  }

  void check_elements(const TiXmlElement* e) const {
    const std::string tag = e->Value();
    const auto allowed = kChildren.find(tag);
    for (const TiXmlElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string ct = c->Value();
      if (const auto later = kLater.find(ct); later != kLater.end()) fail(c, later->second);
      if (allowed == kChildren.end() || !allowed->second.count(ct)) {
        fail(c, "unknown element inside <" + tag + "> (docs/mechanism_file.md lists what a mechanism file holds)");
      }
      if (!kNoEffect.count(ct)) check_elements(c);
    }
  }

  // The <tag name="name"> element, for its line in messages.
  const TiXmlElement* element(const char* tag, const std::string& name) const {
    for (const TiXmlElement* e = doc_.robot->FirstChildElement(tag); e; e = e->NextSiblingElement(tag)) {
      if (name == e->Attribute("name")) return e;
    }
    return doc_.robot;
  }

  void grow(double x, double y) { s_.size = std::max(s_.size, std::hypot(x, y)); }

  // A planar origin: z and roll, pitch zero. Returns yaw.
  double planar_origin(const urdf::Pose& p, const TiXmlElement* e, const std::string& what) const {
    double roll = 0, pitch = 0, yaw = 0;
    p.rotation.getRPY(roll, pitch, yaw);
    const urdf::Vector3& x = p.position;
    if (!(std::abs(x.x) <= kMaxCoordinate && std::abs(x.y) <= kMaxCoordinate && std::isfinite(x.z))) {
      fail(e, what + " origin xyz: expected finite coordinates of at most 1e9 m, got " + triple(x.x, x.y, x.z));
    }
    if (!std::isfinite(roll) || !std::isfinite(pitch) || !std::isfinite(yaw)) {
      fail(e, what + " origin rpy: expected finite angles, got " + triple(roll, pitch, yaw));
    }
    if (std::abs(p.position.z) > kPlaneTolerance) {
      fail(e, what + " origin xyz: z must be 0 (the mechanism moves in the X-Y plane), got " + fmt(p.position.z));
    }
    if (std::abs(roll) > kPlaneTolerance || std::abs(pitch) > kPlaneTolerance) {
      fail(e, what + " origin rpy: roll and pitch must be 0 (only a yaw keeps the plane), got " +
                  triple(roll, pitch, yaw));
    }
    return yaw;
  }

  void read_links() {
    for (const TiXmlElement* e = doc_.robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) {
      const urdf::LinkConstSharedPtr u = doc_.urdf->getLink(e->Attribute("name"));
      PlanarLink l;
      l.name = u->name;
      if (const urdf::InertialSharedPtr& in = u->inertial) {
        const std::string what = "link '" + l.name + "' <inertial>";
        planar_origin(in->origin, e, what);
        if (!(in->mass >= 0 && in->mass <= 1e15)) fail(e, what + " mass: expected [0, 1e15] kg, got " + fmt(in->mass));
        if (!(in->izz >= 0 && in->izz <= 1e15)) fail(e, what + " izz: expected [0, 1e15] kg m^2, got " + fmt(in->izz));
        l.mass = in->mass;
        l.izz = in->izz;
        l.com_x = in->origin.position.x;
        l.com_y = in->origin.position.y;
        if (l.mass == 0 && l.izz > 0) {
          fail(e, what + ": izz " + fmt(l.izz) +
                      " with mass 0: a body with inertia needs a mass (Simbody's rule); give it one (centred on a "
                      "pin's axis it changes nothing but the pin's reaction)");
        }
        l.massless = l.mass == 0 && l.izz == 0;
        grow(l.com_x, l.com_y);
      }
      if (const TiXmlElement* f = e->FirstChildElement("flexible")) read_flexible(f, l);
      s_.links.push_back(l);
    }
  }

  // <flexible> in a link: its beam. The beam carries the link's mass.
  void read_flexible(const TiXmlElement* f, PlanarLink& l) {
    if (f->NextSiblingElement("flexible")) fail(f->NextSiblingElement("flexible"), "one <flexible> per link");
    if (!l.massless) {
      fail(f, "link '" + l.name +
                  "' is flexible: its mass is its beam's (density, area), so its <inertial> must "
                  "be absent or zero, got mass " +
                  fmt(l.mass) + " and izz " + fmt(l.izz));
    }
    only_attributes(f, {"length", "elements", "youngs_modulus", "poisson_ratio", "shear_coefficient", "density", "area",
                        "second_moment", "rayleigh_alpha", "rayleigh_beta", "element"});
    PlanarBeam& b = l.beam;
    b.length = checked(f, "length", Param::L, true, 0);
    b.elements = static_cast<int>(checked(f, "elements", Param::elements, false, b.elements));
    b.E = checked(f, "youngs_modulus", Param::E, true, 0);
    b.nu = checked(f, "poisson_ratio", Param::nu, false, b.nu);
    b.kappa = checked(f, "shear_coefficient", Param::kappa, false, b.kappa);
    b.rho = checked(f, "density", Param::rho, true, 0);
    b.A = checked(f, "area", Param::A, true, 0);
    b.I = checked(f, "second_moment", Param::I, true, 0);
    b.rayleigh_beta = checked(f, "rayleigh_beta", Param::beta, false, b.rayleigh_beta);
    b.rayleigh_alpha = checked(f, "rayleigh_alpha", Param::alpha, false, b.rayleigh_alpha);
    const std::string element = attr(f, "element") ? attr(f, "element") : "3-node";
    if (element != "3-node" && element != "2-node") {
      fail(f, "element: expected 3-node or 2-node, got '" + truncate(element) + "'");
    }
    b.two_node = element == "2-node";
    make_flexible(l, b);
    grow(b.length, 0);
  }

  // The tree from the root, parents first (breadth first: no recursion as
  // deep as the file's chain of links).
  void read_joints(const urdf::LinkConstSharedPtr& root) {
    std::vector<urdf::LinkConstSharedPtr> level = {root};
    for (size_t i = 0; i < level.size(); ++i) {
      for (const urdf::JointSharedPtr& j : level[i]->child_joints) {
        s_.joints.push_back(read_joint(*j));
        grow(s_.joints.back().x, s_.joints.back().y);
        level.push_back(doc_.urdf->getLink(j->child_link_name));
      }
    }
  }

  PlanarJoint read_joint(const urdf::Joint& u) const {
    const TiXmlElement* e = element("joint", u.name);
    const std::string what = "joint '" + u.name + "'";
    PlanarJoint j;
    j.name = u.name;
    j.parent = u.parent_link_name;
    j.child = u.child_link_name;
    j.yaw = planar_origin(u.parent_to_joint_origin_transform, e, what);
    j.x = u.parent_to_joint_origin_transform.position.x;
    j.y = u.parent_to_joint_origin_transform.position.y;
    const urdf::Vector3& a = u.axis;
    switch (u.type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        j.kind = PlanarJointKind::pin;
        if (!(std::abs(a.x) <= kPlaneTolerance && std::abs(a.y) <= kPlaneTolerance && std::abs(a.z) > 0.5)) {
          fail(e, what + " axis: a pin turns about the plane's normal, expected (0 0 1) or (0 0 -1), got " +
                      triple(a.x, a.y, a.z));
        }
        j.sign = a.z > 0 ? 1 : -1;
        break;
      case urdf::Joint::PRISMATIC:
        j.kind = PlanarJointKind::slider;
        if (!(std::abs(a.z) <= kPlaneTolerance && std::hypot(a.x, a.y) > 0.5)) {
          fail(e, what + " axis: a slider moves in the plane, expected a unit axis with z = 0, got " +
                      triple(a.x, a.y, a.z));
        }
        j.axis_x = a.x / std::hypot(a.x, a.y);
        j.axis_y = a.y / std::hypot(a.x, a.y);
        break;
      case urdf::Joint::FIXED:
        j.kind = PlanarJointKind::weld;
        break;
      default:
        fail(e, what + " type: expected revolute, continuous, prismatic or fixed (a planar mechanism), got " +
                    (e->Attribute("type") ? truncate(e->Attribute("type")) : std::string("?")));
    }
    read_joint_extras(u, e, what, j);
    return j;
  }

  // <limit>, <dynamics>, <mimic>.
  void read_joint_extras(const urdf::Joint& u, const TiXmlElement* e, const std::string& what, PlanarJoint& j) const {
    if (u.limits && j.kind != PlanarJointKind::weld) {
      j.has_range = u.type == urdf::Joint::REVOLUTE || u.type == urdf::Joint::PRISMATIC;
      j.lower = u.limits->lower;
      j.upper = u.limits->upper;
      if (j.has_range && !(j.upper >= j.lower)) {
        fail(e, what + " <limit>: expected lower <= upper, got " + fmt(j.lower) + " > " + fmt(j.upper));
      }
      if (!(u.limits->velocity >= 0) || !(u.limits->effort >= 0)) {
        fail(e, what + " <limit>: velocity and effort must be >= 0 (0: no limit), got " + fmt(u.limits->velocity) +
                    " and " + fmt(u.limits->effort));
      }
      j.max_speed = u.limits->velocity;
      j.max_effort = u.limits->effort;
    }
    if (u.dynamics) read_dynamics(*u.dynamics, e, what, j);
    if (u.mimic) fail(e, what + " <mimic>: coupled joints are not modelled (refused rather than dropped)");
  }

  // <dynamics damping friction friction_speed>: viscous and regularised
  // Coulomb friction of the joint.
  void read_dynamics(const urdf::JointDynamics& d, const TiXmlElement* e, const std::string& what,
                     PlanarJoint& j) const {
    const TiXmlElement* x = e->FirstChildElement("dynamics");
    only_attributes(x, {"damping", "friction", "friction_speed", "friction_coefficient"});
    if (!(d.damping >= 0 && d.damping <= 1e9) || !(d.friction >= 0 && d.friction <= 1e9)) {
      fail(x, what + " <dynamics>: damping and friction must be in [0, 1e9], got " + fmt(d.damping) + " and " +
                  fmt(d.friction));
    }
    if (j.kind == PlanarJointKind::weld && (d.damping != 0 || d.friction != 0)) {
      fail(x, what +
                  " <dynamics>: a fixed joint does not move, so damping and friction there would do nothing; "
                  "expected 0, got " +
                  fmt(d.damping) + " and " + fmt(d.friction));
    }
    j.damping = d.damping;
    j.friction = d.friction;
    if (attr(x, "friction_speed")) j.friction_speed = bounded(x, "friction_speed", 1e-12, 1e3, "in (0, 1e3]");
    if (!attr(x, "friction_coefficient")) return;
    j.friction_coefficient = bounded(x, "friction_coefficient", 0, 10, "in [0, 10]");
    if (j.kind != PlanarJointKind::slider && j.friction_coefficient > 0) {
      fail(x, what + " <dynamics> friction_coefficient: only a slider's guide has a normal force to scale; give a " +
                  (j.kind == PlanarJointKind::pin ? "pin's friction torque as friction" : "fixed joint none"));
    }
  }

  // <drive speed> inside one joint of the tree.
  void read_drive() {
    const TiXmlElement* d = nullptr;
    PlanarJoint* j = nullptr;
    for (const TiXmlElement* e = doc_.robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
      for (const TiXmlElement* c = e->FirstChildElement("drive"); c; c = c->NextSiblingElement("drive")) {
        if (d) fail(c, "at most one drive per mechanism");
        d = c;
        for (PlanarJoint& k : s_.joints)
          if (k.name == e->Attribute("name")) j = &k;
      }
    }
    if (!d) return;
    if (!j) fail(d, "its joint is not part of the tree");
    only_attributes(d, {"speed", "stall_torque", "free_speed"});
    if (j->kind == PlanarJointKind::weld) fail(d, "joint '" + j->name + "' is fixed: there is nothing to drive");
    s_.driven = true;
    s_.drive.joint = j->name;
    const bool motor = attr(d, "stall_torque") || attr(d, "free_speed");
    if (motor) {
      s_.drive.kind = PlanarDriveKind::motor;
      s_.drive.stall_effort = bounded(d, "stall_torque", 1e-12, 1e9, "in (0, 1e9] (N m, or N on a slider)");
      s_.drive.free_speed = bounded(d, "free_speed", 1e-12, 1e6, "in (0, 1e6] (rad/s or m/s)");
    }
    s_.drive.speed = number(d, "speed", !motor, 0);
    if ((!motor && s_.drive.speed == 0) || !(std::abs(s_.drive.speed) <= 1e6)) {
      fail(d, std::string("speed: expected a ") + (motor ? "" : "nonzero ") +
                  "speed of magnitude at most 1e6 (rad/s or m/s), got " + fmt(s_.drive.speed));
    }
    if (j->kind == PlanarJointKind::pin && j->has_range && j->upper - j->lower < 2 * M_PI) {
      fail(d, "joint '" + j->name + "' is a revolute joint with a range of " + fmt(j->upper - j->lower) +
                  " rad: a driven crank turns fully (make it continuous)");
    }
    if (!motor && j->max_speed > 0 && std::abs(s_.drive.speed) > j->max_speed) {
      fail(d,
           "speed " + fmt(s_.drive.speed) + " exceeds joint '" + j->name + "' <limit velocity> " + fmt(j->max_speed));
    }
  }

  // <effort_table by="angle" angle_deg effort> or <effort_table by="time"
  // period time effort> inside a joint of the tree: at most one per joint.
  void read_efforts() {
    for (const TiXmlElement* e = doc_.robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
      const TiXmlElement* t = e->FirstChildElement("effort_table");
      if (!t) continue;
      if (t->NextSiblingElement("effort_table"))
        fail(t->NextSiblingElement("effort_table"), "one effort_table per joint");
      const PlanarJoint* j = s_.find_joint(e->Attribute("name"));
      if (!j) fail(t, "its joint is not part of the tree");
      if (j->kind == PlanarJointKind::weld) fail(t, "joint '" + j->name + "' is fixed: an effort there does nothing");
      s_.efforts.push_back(read_effort(t, *j));
    }
  }

  PlanarEffortTable read_effort(const TiXmlElement* t, const PlanarJoint& j) const {
    only_attributes(t, {"by", "period", "angle_deg", "time", "effort"});
    PlanarEffortTable x;
    x.joint = j.name;
    const std::string by = attr(t, "by") ? attr(t, "by") : "";
    const char* list = "time";
    if (by == "angle") {
      x.by = EffortIndex::angle;
      list = "angle_deg";
      x.period = 2 * M_PI;
      if (!s_.driven || s_.find_joint(s_.drive.joint)->kind != PlanarJointKind::pin) {
        fail(t, "by angle: indexed by the driving joint's angle, but no revolute joint has a <drive>");
      }
      if (attr(t, "period") || attr(t, "time")) fail(t, "by angle: period and time belong to a table by time");
    } else if (by == "time") {
      x.by = EffortIndex::time;
      x.period = bounded(t, "period", 1e-9, 1e9, "in (0, 1e9] s");
      if (attr(t, "angle_deg")) fail(t, "by time: angle_deg belongs to a table by angle");
    } else {
      fail(t, "by: expected angle (the driving joint's) or time, got '" + truncate(by) + "'");
    }
    if (!attr(t, list) || !attr(t, "effort")) fail(t, std::string("expected the lists ") + list + " and effort");
    x.at = numbers(t, list);
    x.effort = numbers(t, "effort");
    if (x.at.size() != x.effort.size() || x.at.empty()) {
      fail(t, std::string(list) + " and effort: expected lists of equal, nonzero length, got " +
                  std::to_string(x.at.size()) + " and " + std::to_string(x.effort.size()));
    }
    const double unit = x.by == EffortIndex::angle ? M_PI / 180 : 1.0;
    for (size_t i = 0; i < x.at.size(); ++i) {
      x.at[i] *= unit;
      if (!(x.at[i] >= 0 && x.at[i] < x.period) || (i > 0 && !(x.at[i] > x.at[i - 1]))) {
        fail(t, std::string(list) + ": expected ascending values in [0, " +
                    (x.by == EffortIndex::angle ? "360" : "period") + "), got '" + truncate(attr(t, list)) + "'");
      }
      if (!(std::abs(x.effort[i]) <= 1e9)) fail(t, "effort: expected values in [-1e9, 1e9], got " + fmt(x.effort[i]));
    }
    return x;
  }

  // <gravity g direction> (optional).
  void read_gravity() {
    const TiXmlElement* g = optional(doc_.robot, "gravity");
    if (!g) return;
    only_attributes(g, {"g", "direction"});
    s_.gravity = true;
    if (attr(g, "g")) s_.g = bounded(g, "g", 1e-12, 1e3, "in (0, 1e3] m/s^2");
    if (!attr(g, "direction")) return;
    const std::vector<double> d = numbers(g, "direction");
    if (d.size() != 3 || std::abs(d[2]) > kPlaneTolerance || std::hypot(d[0], d[1]) == 0) {
      fail(g, "direction: expected three numbers with z = 0 and x, y not both 0, got '" +
                  truncate(attr(g, "direction")) + "'");
    }
    s_.gx = d[0] / std::hypot(d[0], d[1]);
    s_.gy = d[1] / std::hypot(d[0], d[1]);
  }

  // A point "x y" or "x y 0" in the plane.
  void point(const TiXmlElement* e, const char* name, double& x, double& y, bool is_point = true) {
    if (!attr(e, name)) fail(e, std::string("missing required attribute ") + name);
    const std::vector<double> p = numbers(e, name);
    if ((p.size() != 2 && p.size() != 3) || (p.size() == 3 && std::abs(p[2]) > kPlaneTolerance)) {
      fail(e, std::string(name) + ": expected 'x y' or 'x y 0' in the link's frame, got '" + truncate(attr(e, name)) +
                  "'");
    }
    x = p[0];
    y = p[1];
    if (std::abs(x) > kMaxCoordinate || std::abs(y) > kMaxCoordinate) {
      fail(e, std::string(name) + ": expected coordinates of at most 1e9 m, got '" + truncate(attr(e, name)) + "'");
    }
    if (is_point) grow(x, y);
  }

  void read_loops() {
    std::set<std::string> names;
    for (const TiXmlElement* e = doc_.robot->FirstChildElement("loop_joint"); e;
         e = e->NextSiblingElement("loop_joint")) {
      s_.loops.push_back(read_loop(e));
      if (!names.insert(s_.loops.back().name).second)
        fail(e, "name: a second loop called '" + s_.loops.back().name + "'");
      // Joints and loops share the outputs' columns (Rx_<name>).
      if (s_.find_joint(s_.loops.back().name))
        fail(e, "name: a joint is called '" + s_.loops.back().name + "' too: name the loop apart");
    }
  }

  PlanarLoop read_loop(const TiXmlElement* e) {
    only_attributes(e, {"name", "type", "link1", "point1", "link2", "point2", "axis"});
    PlanarLoop l;
    if (!attr(e, "name")) fail(e, "missing required attribute name");
    l.name = attr(e, "name");
    const std::string type = attr(e, "type") ? attr(e, "type") : "";
    if (type == "pin") {
      l.kind = PlanarLoopKind::pin;
    } else if (type == "slider") {
      l.kind = PlanarLoopKind::slider;
    } else {
      fail(e, "type: expected pin or slider, got '" + truncate(type) + "'");
    }
    for (const char* k : {"link1", "link2"}) {
      if (!attr(e, k)) fail(e, std::string("missing required attribute ") + k);
      if (!s_.find_link(attr(e, k))) fail(e, std::string(k) + ": no link named '" + truncate(attr(e, k)) + "'");
    }
    l.link1 = attr(e, "link1");
    l.link2 = attr(e, "link2");
    if (l.link1 == l.link2) fail(e, "link1 and link2 are the same link '" + l.link1 + "': nothing to close");
    point(e, "point1", l.x1, l.y1);
    point(e, "point2", l.x2, l.y2);
    if (l.kind == PlanarLoopKind::slider) {
      double ax = 0, ay = 0;
      point(e, "axis", ax, ay, false);
      if (std::hypot(ax, ay) == 0) fail(e, "axis: expected a nonzero direction in link1's frame");
      l.axis_x = ax / std::hypot(ax, ay);
      l.axis_y = ay / std::hypot(ax, ay);
    } else if (attr(e, "axis")) {
      fail(e, "axis: only a slider loop has an axis");
    }
    return l;
  }

  // Where a flexible link is joined: its children and loop points at its
  // ends (any joint may carry it).
  void check_flexible_links() const {
    for (const PlanarJoint& j : s_.joints) {
      const TiXmlElement* e = element("joint", j.name);
      check_at_an_end(e, "joint '" + j.name + "' sits", *s_.find_link(j.parent), j.x, j.y);
    }
    for (size_t k = 0; k < s_.joints.size(); ++k) {
      if (s_.joints[k].friction_coefficient == 0) continue;
      std::string why;
      (void)guide_group(s_, k, why);
      if (!why.empty()) {
        fail(element("joint", s_.joints[k].name)->FirstChildElement("dynamics"),
             "joint '" + s_.joints[k].name + "' <dynamics> friction_coefficient: " + why);
      }
    }
    for (const PlanarLoop& l : s_.loops) {
      const TiXmlElement* e = element("loop_joint", l.name);
      check_at_an_end(e, "loop_joint '" + l.name + "': point1 is", *s_.find_link(l.link1), l.x1, l.y1);
      check_at_an_end(e, "loop_joint '" + l.name + "': point2 is", *s_.find_link(l.link2), l.x2, l.y2);
    }
  }

  // A point on a flexible link is one of its beam's end nodes.
  void check_at_an_end(const TiXmlElement* e, const std::string& what, const PlanarLink& link, double x,
                       double y) const {
    if (!link.flexible) return;
    const double L = link.beam.length, tol = 1e-9 * L;
    if (std::hypot(x, y) <= tol || std::hypot(x - L, y) <= tol) return;
    fail(e, what + " at (" + fmt(x) + " " + fmt(y) + ") on flexible link '" + link.name +
                "': a flexible link is joined at its ends, (0 0) or (" + fmt(L) + " 0)");
  }

  UrdfDocument doc_;
  PlanarMechanismSpec s_;
};

}  // namespace

PlanarMechanismSpec parse_planar_mechanism(const std::string& xml, const std::string& source) {
  return PlanarLoader(source).parse(xml);
}

PlanarMechanismSpec load_planar_mechanism(const std::string& path) {
  return parse_planar_mechanism(read_model_text(path), path);
}

}  // namespace flexcrank::model
