#include "urdf_fidelity.h"

#include <cmath>
#include <cstring>
#include <set>
#include <vector>

namespace flexcrank::model {
namespace {

// Child elements each standard element may hold; urdfdom would drop any
// other silently. transmission and gazebo belong to other tools and have
// no effect here.
const std::set<std::string> kRobotChildren = {"link",    "joint",        "material", "loop_joint",
                                              "gravity", "transmission", "gazebo"};
const std::set<std::string> kLinkChildren = {"inertial", "visual", "collision", "flexible", "piston_load"};
const std::set<std::string> kJointChildren = {
    "parent", "child", "origin", "axis", "limit", "dynamics", "calibration", "safety_controller", "mimic", "drive"};

// Relative agreement of a rod <inertial> with <flexible>: far below any
// physical difference, far above the rounding of a value written with 7+
// significant digits.
constexpr double kInertialTolerance = 1e-6;

std::string list(const std::set<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string vector_text(const std::vector<double>& v) {
  std::string out = "(";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? " " : "") + format_number(v[i]);
  return out + ")";
}

class Fidelity {
 public:
  Fidelity(const XmlReader& in, const UrdfNames& names, MechanismSpec& s) : in_(in), n_(names), s_(s) {}

  void check(const TiXmlElement* robot) const {
    only_children(robot, kRobotChildren);
    for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Value(), name = e->Attribute("name") ? e->Attribute("name") : "";
      if (tag == "link") link(e, name);
      if (tag == "joint") joint(e, name);
    }
  }

 private:
  void only_children(const TiXmlElement* e, const std::set<std::string>& allowed) const {
    for (const TiXmlElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if (!allowed.count(c->Value())) {
        in_.fail(c, "unknown element in <" + std::string(e->Value()) + "> (expected one of " + list(allowed) + ")");
      }
    }
  }

  // An attribute of e that must be all zeros ("expected 0 0 0 for what").
  void require_zeros(const TiXmlElement* e, const char* attribute, const std::string& what) const {
    const std::vector<double> v = in_.numbers(e, attribute);
    for (double x : v) {
      if (x != 0) in_.fail(e, std::string(attribute) + ": expected 0 0 0 for " + what + ", got " + vector_text(v));
    }
  }

  // Every <origin rpy> must be zero: the mechanism's frames are its plane's.
  void zero_rpy(const TiXmlElement* origin, const std::string& whose) const {
    require_zeros(origin, "rpy", whose + " (the slider-crank's frames are not rotated)");
  }

  void link(const TiXmlElement* e, const std::string& name) const {
    only_children(e, kLinkChildren);
    if (name != n_.root && name != n_.crank && name != n_.rod && name != n_.slider) {
      in_.fail(e, "link '" + name + "' is not part of the slider-crank (its links are " + n_.root + ", " + n_.crank +
                      ", " + n_.rod + ", " + n_.slider + "): extra bodies are refused");
    }
    const TiXmlElement* inertial = e->FirstChildElement("inertial");
    if (!inertial) return;
    if (name == n_.crank) crank_inertial(inertial);
    if (name == n_.rod) rod_inertial(inertial);
    // The root is fixed, and the slider translates: only its mass acts (read
    // with the loop joint); its inertia and centre of mass have no effect.
  }

  // The crank turns about a fixed axis through O: its centre of mass must be
  // on that axis (a balanced crank; an offset one would need gravity's and
  // the bearing's share), and its inertia about the axis joins a motor's
  // flywheel (at prescribed speed it changes nothing: constant speed, no
  // torque on a balanced crank).
  void crank_inertial(const TiXmlElement* inertial) const {
    if (const TiXmlElement* o = inertial->FirstChildElement("origin")) {
      zero_rpy(o, "the crank's inertial");
      require_zeros(o, "xyz", "the crank's centre of mass (on its axis: a balanced crank)");
    }
    if (const TiXmlElement* i = inertial->FirstChildElement("inertia")) {
      const double izz = in_.number(i, "izz", false, 0);
      if (!(izz >= 0 && izz <= 1e9)) in_.fail(i, "izz: expected in [0, 1e9] kg m^2, got " + format_number(izz));
      if (s_.motor.torque_driven) s_.motor.flywheel_inertia += izz;
    }
  }

  void agree(const TiXmlElement* e, const char* attribute, double given, double expected, double scale,
             const std::string& what) const {
    if (std::abs(given - expected) > kInertialTolerance * scale) {
      in_.fail(e, std::string(attribute) + ": expected " + what + " = " + format_number(expected) +
                      " from <flexible> (the rod's inertia comes from its density and section), got " +
                      format_number(given));
    }
  }

  // A rod <inertial> must say what <flexible> says: mass rho A L at L/2 on the
  // rod's axis, izz about it rho A L^3 / 12 + rho I L.
  void rod_inertial(const TiXmlElement* inertial) const {
    const double m = s_.rho * s_.A * s_.L;
    if (const TiXmlElement* mass = inertial->FirstChildElement("mass")) {
      agree(mass, "value", in_.number(mass, "value", false, 0), m, m, "rho A L");
    }
    if (const TiXmlElement* o = inertial->FirstChildElement("origin")) {
      zero_rpy(o, "the rod's inertial");
      std::vector<double> xyz = in_.numbers(o, "xyz");
      xyz.resize(3, 0.0);
      for (int k = 0; k < 3; ++k) {
        agree(o, "xyz", xyz[static_cast<size_t>(k)], k == 0 ? s_.L / 2 : 0.0, s_.L,
              k == 0 ? "the rod's centre L / 2" : "0 across the rod");
      }
    }
    if (const TiXmlElement* i = inertial->FirstChildElement("inertia")) {
      const double izz = m * s_.L * s_.L / 12 + s_.rho * s_.I * s_.L;
      agree(i, "izz", in_.number(i, "izz", false, 0), izz, izz, "rho A L^3 / 12 + rho I L");
    }
  }

  void joint(const TiXmlElement* e, const std::string& name) const {
    only_children(e, kJointChildren);
    if (name != n_.crank_joint && name != n_.pin && name != n_.guide) {
      in_.fail(e, "joint '" + name + "' is not part of the slider-crank (its joints are " + n_.crank_joint + ", " +
                      n_.pin + ", " + n_.guide + "): extra joints are refused");
    }
    const std::string whose = "joint '" + name + "'";
    if (const TiXmlElement* o = e->FirstChildElement("origin")) {
      zero_rpy(o, whose);
      if (name == n_.crank_joint) {
        require_zeros(o, "xyz",
                      "the crank joint '" + n_.crank_joint + "' (its pivot is the origin O, on the slider axis)");
      }
    }
    if (const TiXmlElement* d = e->FirstChildElement("dynamics")) {
      for (const char* a : {"damping", "friction"}) {
        const double v = in_.number(d, a, false, 0);
        if (v != 0) {
          in_.fail(d, std::string(a) + ": expected 0 for " + whose +
                          " (joint damping and friction are not in the slider-crank model; the slider's friction is "
                          "<piston_load friction>), got " +
                          format_number(v));
        }
      }
    }
    if (const TiXmlElement* m = e->FirstChildElement("mimic")) {
      in_.fail(m, "refused for " + whose + " (the slider-crank has one degree of freedom, set by its drive)");
    }
    if (const TiXmlElement* l = e->FirstChildElement("limit")) limit(l, name, whose);
  }

  // Limits are checked against the motion: the crank and the pin at A turn
  // fully every revolution, the slider travels over [L - r, L + r] from O.
  // The crank joint's velocity limit, when given (> 0), must allow the
  // drive's speed. Effort limits are not enforced: torques are outputs.
  void limit(const TiXmlElement* l, const std::string& name, const std::string& whose) const {
    const char* type = l->Parent()->ToElement()->Attribute("type");
    const double lower = in_.number(l, "lower", false, 0), upper = in_.number(l, "upper", false, 0);
    if (type && std::strcmp(type, "revolute") == 0 && !(upper - lower >= 2 * M_PI)) {
      in_.fail(l, "lower, upper: " + whose +
                      " turns fully every revolution, so it needs upper - lower >= 2 pi (or "
                      "type continuous), got [" +
                      format_number(lower) + ", " + format_number(upper) + "]");
    }
    if (name == n_.guide) {
      const TiXmlElement* joint = l->Parent()->ToElement();
      const TiXmlElement* o = joint->FirstChildElement("origin");
      std::vector<double> xyz = o ? in_.numbers(o, "xyz") : std::vector<double>{};
      xyz.resize(3, 0.0);
      const double from = s_.L - s_.r - xyz[0], to = s_.L + s_.r - xyz[0];
      if (!(lower <= from && upper >= to)) {
        in_.fail(l, "lower, upper: the slider travels over [" + format_number(from) + ", " + format_number(to) +
                        "] m on " + whose + " (L -+ r), outside its limits [" + format_number(lower) + ", " +
                        format_number(upper) + "]");
      }
    }
    const double velocity = in_.number(l, "velocity", false, 0);
    if (name == n_.crank_joint && velocity > 0 && velocity < s_.Omega) {
      in_.fail(l, "velocity: " + whose + "'s limit " + format_number(velocity) + " rad/s is below the drive's speed " +
                      format_number(s_.Omega) + " rad/s");
    }
  }

  const XmlReader& in_;
  const UrdfNames& n_;
  MechanismSpec& s_;
};

}  // namespace

void check_standard_elements(const XmlReader& in, const TiXmlElement* robot, const UrdfNames& names, MechanismSpec& s) {
  Fidelity(in, names, s).check(robot);
}

}  // namespace flexcrank::model
