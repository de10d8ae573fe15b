#include "flexcrank/model/model_loader.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <set>
#include <sstream>
#include <vector>

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include "urdf_document.h"
#include "urdf_fidelity.h"
#include "xml_reader.h"

namespace flexcrank::model {
namespace {

// The names the readers resolve, for the checks that follow them.
struct Topology {
  std::string root, crank, rod, slider;
  urdf::JointConstSharedPtr crank_joint, pin, guide;
};

// One reader per element of the model file; parse() calls them in order.
class Loader : public XmlReader {
 public:
  explicit Loader(std::string source) : XmlReader(std::move(source)) {}

  MechanismSpec parse(const std::string& xml) {
    read_urdf_document(*this, xml, doc_);
    t_.root = doc_.urdf->getRoot()->name;
    s_.source = source();
    read_flexible();
    read_pin();
    read_crank_and_drive();
    read_gravity();
    read_loop_joint();
    read_piston_load();
    validate(s_, source());
    check_standard_elements(*this, doc_.robot, names(), s_);
    return s_;
  }

 private:
  UrdfNames names() const {
    return {t_.root, t_.crank, t_.rod, t_.slider, t_.crank_joint->name, t_.pin->name, t_.guide->name};
  }

  // The joint whose child is `link`, or null.
  urdf::JointConstSharedPtr joint_to(const std::string& link) const {
    for (const auto& j : doc_.urdf->joints_) {
      if (j.second->child_link_name == link) return j.second;
    }
    return nullptr;
  }

  // <flexible> in the rod's <link>: the beam.
  void read_flexible() {
    const TiXmlElement* flex = unique(doc_.robot, "flexible");
    const TiXmlElement* rod_link = flex->Parent() ? flex->Parent()->ToElement() : nullptr;
    if (!rod_link || std::strcmp(rod_link->Value(), "link") != 0 || !rod_link->Attribute("name")) {
      fail(flex, "must be a direct child of the rod's <link>");
    }
    t_.rod = rod_link->Attribute("name");
    only_attributes(flex, {"length", "elements", "youngs_modulus", "poisson_ratio", "shear_coefficient", "density",
                           "area", "second_moment", "rayleigh_alpha", "rayleigh_beta", "geometric_stiffness",
                           "shear_deformation", "mass_model", "modes", "quasi_static_above", "strain_limit"});
    s_.L = checked(flex, "length", Param::L, true, 0);
    s_.elements = static_cast<int>(checked(flex, "elements", Param::elements, false, s_.elements));
    s_.E = checked(flex, "youngs_modulus", Param::E, true, 0);
    s_.nu = checked(flex, "poisson_ratio", Param::nu, false, s_.nu);
    s_.kappa = checked(flex, "shear_coefficient", Param::kappa, false, s_.kappa);
    s_.rho = checked(flex, "density", Param::rho, true, 0);
    s_.A = checked(flex, "area", Param::A, true, 0);
    s_.I = checked(flex, "second_moment", Param::I, true, 0);
    s_.rayleigh_alpha = checked(flex, "rayleigh_alpha", Param::alpha, false, s_.rayleigh_alpha);
    s_.rayleigh_beta = checked(flex, "rayleigh_beta", Param::beta, false, s_.rayleigh_beta);
    s_.modes = static_cast<int>(checked(flex, "modes", Param::modes, false, s_.modes));
    s_.quasi_static_above = checked(flex, "quasi_static_above", Param::quasi_static, false, s_.quasi_static_above);
    s_.strain_limit = checked(flex, "strain_limit", Param::strain_limit, false, s_.strain_limit);
    s_.geometric_stiffness = boolean(flex, "geometric_stiffness", s_.geometric_stiffness);
    s_.shear_deformation = boolean(flex, "shear_deformation", s_.shear_deformation);
    if (const char* m = attr(flex, "mass_model")) {
      const std::string v(m);
      if (v == "consistent") {
        s_.mass = fe::MassModel::consistent;
      } else if (v == "lumped") {
        s_.mass = fe::MassModel::lumped;
      } else {
        fail(flex, "mass_model: expected consistent or lumped, got '" + truncate(v) + "'");
      }
    }
  }

  // The pin at A: the joint whose child is the rod; its parent is the crank,
  // its origin's x the crank length.
  void read_pin() {
    t_.pin = joint_to(t_.rod);
    if (!t_.pin) fail("no joint has the rod link '" + t_.rod + "' as its child (the crank pin at A)");
    const urdf::Joint& pin = *t_.pin;
    require_turning(pin, "crank pin at A");
    const urdf::Vector3& pa = pin.parent_to_joint_origin_transform.position;
    if (pa.y != 0 || pa.z != 0) {
      fail("joint '" + pin.name + "' origin xyz: expected (r 0 0) along the crank, got (" + format_number(pa.x) + " " +
           format_number(pa.y) + " " + format_number(pa.z) + ")");
    }
    s_.r = pa.x;
    if (const std::string e = range_error(Param::r, s_.r); !e.empty()) {
      fail("joint '" + pin.name + "' origin xyz (crank length r): " + e);
    }
    t_.crank = pin.parent_link_name;
  }

  // The crank's joint to the root and <drive> inside it: speed, or a motor.
  void read_crank_and_drive() {
    t_.crank_joint = joint_to(t_.crank);
    if (!t_.crank_joint) fail("no joint drives the crank link '" + t_.crank + "'");
    const urdf::Joint& cj = *t_.crank_joint;
    require_turning(cj, "crank");
    if (cj.parent_link_name != t_.root) {
      fail("joint '" + cj.name + "' (crank): its parent must be the root link '" + t_.root + "'");
    }
    require_axis(cj, 0, 0, 1, "crank (counter-clockwise about +Z)");
    require_axis(*t_.pin, 0, 0, 1, "crank pin (about +Z)");
    const TiXmlElement* drive = unique(doc_.robot, "drive");
    const TiXmlElement* drive_joint = drive->Parent() ? drive->Parent()->ToElement() : nullptr;
    if (!drive_joint || std::strcmp(drive_joint->Value(), "joint") != 0 || !drive_joint->Attribute("name") ||
        cj.name != drive_joint->Attribute("name")) {
      fail(drive, "must be inside the crank's joint '" + cj.name + "'");
    }
    only_attributes(drive, {"speed", "stall_torque", "free_speed", "flywheel_inertia"});
    s_.Omega = checked(drive, "speed", Param::Omega, true, 0);
    const int given = (attr(drive, "stall_torque") ? 1 : 0) + (attr(drive, "free_speed") ? 1 : 0) +
                      (attr(drive, "flywheel_inertia") ? 1 : 0);
    if (given > 0 && given < 3)
      fail(drive, "a motor drive needs stall_torque, free_speed and flywheel_inertia together");
    if (given == 3) {
      s_.motor.torque_driven = true;
      s_.motor.stall_torque = bounded(drive, "stall_torque", 0, 1e9, "in [0, 1e9] N m");
      s_.motor.free_speed = bounded(drive, "free_speed", 1e-12, 1e6, "in (0, 1e6] rad/s");
      s_.motor.flywheel_inertia = bounded(drive, "flywheel_inertia", 1e-12, 1e9, "in (0, 1e9] kg m^2");
    }
  }

  // <gravity g> (optional): along -Y.
  void read_gravity() {
    if (const TiXmlElement* g = optional(doc_.robot, "gravity")) {
      only_attributes(g, {"g"});
      s_.gravity = true;
      if (attr(g, "g")) s_.g = bounded(g, "g", 1e-12, 1e3, "in (0, 1e3] m/s^2");
    }
  }

  // <loop_joint type="slider_end">: the closure at B, the slider link, its
  // prismatic guide from the root and the slider's mass.
  void read_loop_joint() {
    const TiXmlElement* loop = unique(doc_.robot, "loop_joint");
    only_attributes(loop, {"name", "type", "boundary", "link", "slider"});
    const char* type = attr(loop, "type");
    if (!type || std::string(type) != "slider_end") {
      fail(loop, std::string("type: expected slider_end, got '") + (type ? truncate(type) : "") + "'");
    }
    if (!attr(loop, "name")) fail(loop, "missing required attribute name");
    if (const char* b = attr(loop, "boundary")) {
      const std::string v(b);
      if (v == "slider") {
        s_.bc = fe::BoundaryCondition::slider;
      } else if (v == "pinned") {
        s_.bc = fe::BoundaryCondition::pinned;
      } else {
        fail(loop, "boundary: expected slider or pinned, got '" + truncate(v) + "'");
      }
    }
    const char* link = attr(loop, "link");
    if (!link) fail(loop, "missing required attribute link");
    if (t_.rod != link) fail(loop, "link: expected the flexible rod '" + t_.rod + "', got '" + truncate(link) + "'");
    const char* slider = attr(loop, "slider");
    if (!slider) fail(loop, "missing required attribute slider");
    t_.slider = slider;
    const urdf::LinkConstSharedPtr slider_link = doc_.urdf->getLink(slider);
    if (!slider_link) fail(loop, "slider: no link named '" + truncate(slider) + "'");
    t_.guide = joint_to(t_.slider);
    if (!t_.guide || t_.guide->type != urdf::Joint::PRISMATIC || t_.guide->parent_link_name != t_.root) {
      fail(loop, "slider: link '" + t_.slider + "' must hang from the root link by a prismatic joint");
    }
    require_axis(*t_.guide, 1, 0, 0, "slider guide (along +X)");
    const urdf::Vector3& g0 = t_.guide->parent_to_joint_origin_transform.position;
    if (g0.y != 0 || g0.z != 0)
      fail("joint '" + t_.guide->name + "' origin xyz: the slider axis must be the X axis through O");
    if (slider_link->inertial) {
      s_.slider_mass = slider_link->inertial->mass;
      if (const std::string e = range_error(Param::slider_mass, s_.slider_mass); !e.empty()) {
        fail("link '" + t_.slider + "' <inertial><mass value>: " + e);
      }
    }
  }

  // <piston_load> (optional) in the slider's link: gas table and friction.
  void read_piston_load() {
    const TiXmlElement* p = optional(doc_.robot, "piston_load");
    if (!p) return;
    const TiXmlElement* holder = p->Parent() ? p->Parent()->ToElement() : nullptr;
    if (!holder || std::strcmp(holder->Value(), "link") != 0 || !holder->Attribute("name") ||
        holder->Attribute("name") != t_.slider) {
      fail(p, "must be a direct child of the slider's <link name=\"" + truncate(t_.slider) + "\">");
    }
    only_attributes(p, {"gas_theta_deg", "gas_force", "friction", "friction_speed"});
    const std::vector<double> degrees = numbers(p, "gas_theta_deg");
    s_.piston.gas_force = numbers(p, "gas_force");
    if (degrees.size() != s_.piston.gas_force.size()) {
      fail(p, "gas_theta_deg and gas_force: expected as many angles as forces, got " + std::to_string(degrees.size()) +
                  " and " + std::to_string(s_.piston.gas_force.size()));
    }
    for (size_t i = 0; i < degrees.size(); ++i) {
      const double t = degrees[i];
      s_.piston.gas_theta.push_back(t * M_PI / 180);
      if (!(t >= 0 && t < 360) || (i > 0 && !(t > degrees[i - 1]))) {
        fail(p, "gas_theta_deg: expected ascending angles in [0, 360), got " + format_number(t) + " at position " +
                    std::to_string(i + 1));
      }
      if (std::abs(s_.piston.gas_force[i]) > 1e9) {
        fail(p, "gas_force: expected forces in [-1e9, 1e9] N, got " + format_number(s_.piston.gas_force[i]));
      }
    }
    if (attr(p, "friction")) s_.piston.friction = bounded(p, "friction", 0, 10, "in [0, 10]");
    if (attr(p, "friction_speed"))
      s_.piston.friction_speed = bounded(p, "friction_speed", 1e-9, 1e3, "in (0, 1e3] m/s");
  }

  void require_turning(const urdf::Joint& j, const char* role) const {
    if (j.type != urdf::Joint::REVOLUTE && j.type != urdf::Joint::CONTINUOUS) {
      fail("joint '" + j.name + "' (" + role + "): expected type revolute or continuous");
    }
  }

  void require_axis(const urdf::Joint& j, double x, double y, double z, const char* what) const {
    const urdf::Vector3& a = j.axis;
    if (a.x != x || a.y != y || a.z != z) {
      fail("joint '" + j.name + "' axis: expected (" + format_number(x) + " " + format_number(y) + " " +
           format_number(z) + ") for the " + what + ", got (" + format_number(a.x) + " " + format_number(a.y) + " " +
           format_number(a.z) + ")");
    }
  }

  UrdfDocument doc_;
  Topology t_;
  MechanismSpec s_;  // its members hold the defaults of every optional attribute
};

}  // namespace

MechanismSpec parse_model(const std::string& xml, const std::string& source) {
  return Loader(source).parse(xml);
}

MechanismSpec load_model(const std::string& path) {
  return parse_model(read_model_text(path), path);
}

}  // namespace flexcrank::model
