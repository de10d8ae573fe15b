#include "flexcrank/model/model_loader.h"

#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <vector>

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

namespace flexcrank::model {
namespace {

// Limits on the text itself, checked before any XML parser sees it
// (TinyXML 1 recurses once per nesting level).
constexpr size_t kMaxFileBytes = 4u << 20;
constexpr int kMaxNesting = 64;

// Captures urdfdom's console-bridge messages instead of printing them, so
// that the one-line error is all a user sees.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

std::string one_line(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// First byte offset that is not valid UTF-8, or npos.
size_t invalid_utf8(const std::string& s) {
  size_t i = 0;
  const size_t n = s.size();
  while (i < n) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    int len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (len == 0 || (len > 1 && c < 0xC2 && len == 2) || i + static_cast<size_t>(len) > n) return i;
    for (int k = 1; k < len; ++k) {
      if ((static_cast<unsigned char>(s[i + static_cast<size_t>(k)]) >> 6) != 0x2) return i;
    }
    i += static_cast<size_t>(len);
  }
  return std::string::npos;
}

bool contains_nocase(const std::string& s, const char* what) {
  const size_t m = std::strlen(what);
  for (size_t i = 0; i + m <= s.size(); ++i) {
    size_t k = 0;
    while (k < m && std::toupper(static_cast<unsigned char>(s[i + k])) == what[k]) ++k;
    if (k == m) return true;
  }
  return false;
}

// Deepest element nesting, from a scan of the tags (comments, CDATA and
// processing instructions are skipped). Over-approximates on odd input,
// which is the safe side.
int max_nesting(const std::string& s) {
  int depth = 0, deepest = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '<') continue;
    if (s.compare(i, 4, "<!--") == 0) {
      const size_t e = s.find("-->", i + 4);
      if (e == std::string::npos) break;
      i = e + 2;
      continue;
    }
    const char next = i + 1 < s.size() ? s[i + 1] : '\0';
    if (next == '?' || next == '!') continue;
    const size_t close = s.find('>', i);
    if (close == std::string::npos) break;
    if (next == '/') {
      --depth;
    } else if (s[close - 1] != '/') {
      deepest = std::max(deepest, ++depth);
    }
    i = close;
  }
  return deepest;
}

class Loader {
 public:
  explicit Loader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& what) const { throw InputError(one_line(source_ + ": " + what)); }
  [[noreturn]] void fail(const TiXmlElement* e, const std::string& what) const {
    std::ostringstream os;
    os << "line " << e->Row() << ": <" << e->Value() << ">: " << what;
    fail(os.str());
  }

  // Attribute helpers: strict numbers, no trailing text, finite.
  const char* attr(const TiXmlElement* e, const char* name) const { return e->Attribute(name); }
  double number(const TiXmlElement* e, const char* name, bool required, double fallback) const {
    const char* text = attr(e, name);
    if (!text) {
      if (required) fail(e, std::string("missing required attribute ") + name);
      return fallback;
    }
    const std::string t(text);
    const char* b = t.c_str();
    while (std::isspace(static_cast<unsigned char>(*b))) ++b;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(b, &end);
    const char* rest = end;
    while (rest && std::isspace(static_cast<unsigned char>(*rest))) ++rest;
    if (end == b || *rest != '\0') {
      fail(e, std::string(name) + ": expected a number, got '" + truncate(t) + "'");
    }
    if (!std::isfinite(v)) fail(e, std::string(name) + ": expected a finite number, got '" + truncate(t) + "'");
    return v;
  }
  double checked(const TiXmlElement* e, const char* name, Param p, bool required, double fallback) const {
    const double v = number(e, name, required, fallback);
    const std::string err = range_error(p, v);
    if (!err.empty()) fail(e, std::string(name) + ": " + err);
    return v;
  }
  // true/1 or false/0; the fallback when absent.
  bool boolean(const TiXmlElement* e, const char* name, bool fallback) const {
    const char* text = attr(e, name);
    if (!text) return fallback;
    const std::string v(text);
    if (v == "true" || v == "1") return true;
    if (v == "false" || v == "0") return false;
    fail(e, std::string(name) + ": expected true or false, got '" + truncate(v) + "'");
  }
  static std::string truncate(const std::string& s) {
    return s.size() <= 40 ? s : s.substr(0, 40) + "...(" + std::to_string(s.size()) + " bytes)";
  }
  void only_attributes(const TiXmlElement* e, std::set<std::string> allowed) const {
    for (const TiXmlAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
      if (!allowed.count(a->Name())) {
        std::string list;
        for (const std::string& s : allowed) list += (list.empty() ? "" : ", ") + s;
        fail(e, std::string("unknown attribute '") + truncate(a->Name()) + "' (expected one of " + list + ")");
      }
    }
  }

  // All elements named `tag` anywhere below root.
  static void collect(const TiXmlElement* root, const char* tag, std::vector<const TiXmlElement*>& out) {
    for (const TiXmlElement* c = root->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if (std::strcmp(c->Value(), tag) == 0) out.push_back(c);
      collect(c, tag, out);
    }
  }
  // An attribute in [lo, hi] (range: the message's wording).
  double bounded(const TiXmlElement* e, const char* name, double lo, double hi, const char* range) const {
    const double v = number(e, name, true, 0);
    if (!(v >= lo && v <= hi)) fail(e, std::string(name) + ": expected " + range + ", got " + format_number(v));
    return v;
  }
  // A whitespace-separated list of finite numbers (at most 10000).
  std::vector<double> numbers(const TiXmlElement* e, const char* name) const {
    std::vector<double> out;
    const char* text = attr(e, name);
    if (!text) return out;
    std::istringstream in(text);
    std::string item;
    while (in >> item) {
      char* end = nullptr;
      const double v = std::strtod(item.c_str(), &end);
      if (end == item.c_str() || *end != '\0' || !std::isfinite(v)) {
        fail(e, std::string(name) + ": expected finite numbers separated by spaces, got '" + truncate(item) + "'");
      }
      if (out.size() >= 10000) fail(e, std::string(name) + ": more than 10000 numbers");
      out.push_back(v);
    }
    return out;
  }
  // The element named tag, if there is one (at most one).
  const TiXmlElement* optional(const TiXmlElement* root, const char* tag) const {
    std::vector<const TiXmlElement*> all;
    collect(root, tag, all);
    if (all.size() > 1)
      fail(all[1],
           std::string("duplicated element <") + tag + "> (first at line " + std::to_string(all[0]->Row()) + ")");
    return all.empty() ? nullptr : all[0];
  }
  const TiXmlElement* unique(const TiXmlElement* root, const char* tag) const {
    std::vector<const TiXmlElement*> all;
    collect(root, tag, all);
    if (all.empty()) fail(std::string("missing required element <") + tag + ">");
    if (all.size() > 1)
      fail(all[1],
           std::string("duplicated element <") + tag + "> (first at line " + std::to_string(all[0]->Row()) + ")");
    return all[0];
  }

  // urdfdom 3.0 hands some messages that quote the file (a malformed number,
  // a name) to console_bridge as the printf format itself, so a '%' in an
  // attribute value or text (after entity decoding) reaches vsnprintf as a
  // conversion: '%n' writes through a garbage pointer (found by the fuzzer).
  // No URDF number or name needs one; refuse it before urdfdom sees the file.
  // Comments are safe (the parser drops them).
  void refuse_percent(const TiXmlNode* node) const {
    for (const TiXmlNode* c = node->FirstChild(); c; c = c->NextSibling()) {
      if (const TiXmlElement* e = c->ToElement()) {
        if (std::strchr(e->Value(), '%')) fail(e, "'%' in an element name is refused");
        for (const TiXmlAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
          if (std::strchr(a->Name(), '%') || std::strchr(a->Value(), '%')) {
            fail(e, std::string(a->Name()) + "='" + truncate(a->Value()) +
                        "': '%' is refused in model files (urdfdom would read it as a printf format)");
          }
        }
        refuse_percent(e);
      } else if (const TiXmlText* t = c->ToText()) {
        if (std::strchr(t->Value(), '%')) {
          const TiXmlElement* parent = node->ToElement();
          const std::string what = "text '" + truncate(t->Value()) +
                                   "': '%' is refused in model files (urdfdom would read it as a printf format)";
          if (parent) fail(parent, what);
          fail(what);
        }
      }
    }
  }

  // To be split with the model file's honour-or-refuse table (docs/architecture.md).
  MechanismSpec parse(const std::string& xml) {  // NOLINT(readability-function-size)
    if (xml.size() > kMaxFileBytes) {
      fail("file too large: " + std::to_string(xml.size()) + " bytes (limit " + std::to_string(kMaxFileBytes) + ")");
    }
    if (xml.find('\0') != std::string::npos) fail("not a text file (contains NUL bytes)");
    const size_t bad = invalid_utf8(xml);
    if (bad != std::string::npos) fail("not valid UTF-8 at byte offset " + std::to_string(bad));
    if (contains_nocase(xml, "<!DOCTYPE")) {
      fail("DOCTYPE declarations are refused (no DTDs or entities in model files)");
    }
    if (contains_nocase(xml, "<!ENTITY")) fail("ENTITY declarations are refused");
    const int nesting = max_nesting(xml);
    if (nesting > kMaxNesting) {
      fail("elements nested " + std::to_string(nesting) + " deep (limit " + std::to_string(kMaxNesting) + ")");
    }
    TiXmlDocument doc;
    doc.Parse(xml.c_str(), nullptr, TIXML_ENCODING_UTF8);
    if (doc.Error()) {
      std::ostringstream os;
      os << "not XML: " << doc.ErrorDesc() << " at line " << doc.ErrorRow();
      fail(os.str());
    }
    refuse_percent(&doc);
    const TiXmlElement* robot = doc.RootElement();
    if (!robot || std::strcmp(robot->Value(), "robot") != 0) {
      fail(std::string("expected a <robot> root element, got <") + (robot ? truncate(robot->Value()) : "") + ">");
    }

    // Structure of the standard tags, checked here first: messages with line
    // numbers, and urdfdom 3.0 leaks its partial tree on some of these error
    // paths (found by the fuzzer; tests/fuzz/lsan.supp).
    for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Value();
      if ((tag == "link" || tag == "joint") && !e->Attribute("name")) fail(e, "missing required attribute name");
      if (tag != "joint") continue;
      if (!e->Attribute("type")) fail(e, "missing required attribute type");
      for (const char* end : {"parent", "child"}) {
        const TiXmlElement* c = e->FirstChildElement(end);
        if (!c || !c->Attribute("link")) fail(e, std::string("missing <") + end + " link=...>");
        if (c->NextSiblingElement(end))
          fail(c->NextSiblingElement(end), std::string("duplicated element <") + end + ">");
      }
    }

    // Standard URDF through urdfdom (its messages captured, not printed).
    urdf::ModelInterfaceSharedPtr urdf;
    std::string urdf_error;
    {
      static std::mutex m;  // console_bridge's handler is global
      std::lock_guard<std::mutex> lock(m);
      CaptureHandler capture;
      console_bridge::useOutputHandler(&capture);
      console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_ERROR);
      try {
        urdf = urdf::parseURDF(xml);
      } catch (const std::exception& e) {
        capture.first_error = e.what();
        urdf.reset();
      }
      console_bridge::restorePreviousOutputHandler();
      urdf_error = capture.first_error;
    }
    if (!urdf) fail("not a valid URDF: " + (urdf_error.empty() ? std::string("urdfdom rejected it") : urdf_error));

    MechanismSpec s;  // its members hold the defaults of every optional attribute
    s.source = source_;

    // The rod: the link that holds <flexible>.
    const TiXmlElement* flex = unique(robot, "flexible");
    const TiXmlElement* rod_link = flex->Parent() ? flex->Parent()->ToElement() : nullptr;
    if (!rod_link || std::strcmp(rod_link->Value(), "link") != 0 || !rod_link->Attribute("name")) {
      fail(flex, "must be a direct child of the rod's <link>");
    }
    const std::string rod = rod_link->Attribute("name");
    only_attributes(flex, {"length", "elements", "youngs_modulus", "poisson_ratio", "shear_coefficient", "density",
                           "area", "second_moment", "rayleigh_alpha", "rayleigh_beta", "geometric_stiffness",
                           "shear_deformation", "mass_model", "modes", "quasi_static_above", "strain_limit"});
    s.L = checked(flex, "length", Param::L, true, 0);
    s.elements = static_cast<int>(checked(flex, "elements", Param::elements, false, s.elements));
    s.E = checked(flex, "youngs_modulus", Param::E, true, 0);
    s.nu = checked(flex, "poisson_ratio", Param::nu, false, s.nu);
    s.kappa = checked(flex, "shear_coefficient", Param::kappa, false, s.kappa);
    s.rho = checked(flex, "density", Param::rho, true, 0);
    s.A = checked(flex, "area", Param::A, true, 0);
    s.I = checked(flex, "second_moment", Param::I, true, 0);
    s.rayleigh_alpha = checked(flex, "rayleigh_alpha", Param::alpha, false, s.rayleigh_alpha);
    s.rayleigh_beta = checked(flex, "rayleigh_beta", Param::beta, false, s.rayleigh_beta);
    s.modes = static_cast<int>(checked(flex, "modes", Param::modes, false, s.modes));
    s.quasi_static_above = checked(flex, "quasi_static_above", Param::quasi_static, false, s.quasi_static_above);
    s.strain_limit = checked(flex, "strain_limit", Param::strain_limit, false, s.strain_limit);
    s.geometric_stiffness = boolean(flex, "geometric_stiffness", s.geometric_stiffness);
    s.shear_deformation = boolean(flex, "shear_deformation", s.shear_deformation);
    if (const char* m = attr(flex, "mass_model")) {
      const std::string v(m);
      if (v == "consistent")
        s.mass = fe::MassModel::consistent;
      else if (v == "lumped")
        s.mass = fe::MassModel::lumped;
      else
        fail(flex, "mass_model: expected consistent or lumped, got '" + truncate(v) + "'");
    }

    // The pin at A: the joint whose child is the rod; its parent is the crank.
    urdf::JointConstSharedPtr pin;
    for (const auto& j : urdf->joints_) {
      if (j.second->child_link_name == rod) pin = j.second;
    }
    if (!pin) fail("no joint has the rod link '" + rod + "' as its child (the crank pin at A)");
    if (pin->type != urdf::Joint::REVOLUTE && pin->type != urdf::Joint::CONTINUOUS) {
      fail("joint '" + pin->name + "' (crank pin at A): expected type revolute or continuous");
    }
    const urdf::Vector3& pa = pin->parent_to_joint_origin_transform.position;
    if (pa.y != 0 || pa.z != 0) {
      fail("joint '" + pin->name + "' origin xyz: expected (r 0 0) along the crank, got (" + format_number(pa.x) + " " +
           format_number(pa.y) + " " + format_number(pa.z) + ")");
    }
    s.r = pa.x;
    if (const std::string e = range_error(Param::r, s.r); !e.empty()) {
      fail("joint '" + pin->name + "' origin xyz (crank length r): " + e);
    }
    const std::string crank = pin->parent_link_name;

    // The drive: <drive speed> inside the crank's revolute joint to the root.
    urdf::JointConstSharedPtr crank_joint;
    for (const auto& j : urdf->joints_) {
      if (j.second->child_link_name == crank) crank_joint = j.second;
    }
    if (!crank_joint) fail("no joint drives the crank link '" + crank + "'");
    if (crank_joint->type != urdf::Joint::REVOLUTE && crank_joint->type != urdf::Joint::CONTINUOUS) {
      fail("joint '" + crank_joint->name + "' (crank): expected type revolute or continuous");
    }
    if (crank_joint->parent_link_name != urdf->getRoot()->name) {
      fail("joint '" + crank_joint->name + "' (crank): its parent must be the root link '" + urdf->getRoot()->name +
           "'");
    }
    require_axis(crank_joint, 0, 0, 1, "crank (counter-clockwise about +Z)");
    require_axis(pin, 0, 0, 1, "crank pin (about +Z)");
    const TiXmlElement* drive = unique(robot, "drive");
    const TiXmlElement* drive_joint = drive->Parent() ? drive->Parent()->ToElement() : nullptr;
    if (!drive_joint || std::strcmp(drive_joint->Value(), "joint") != 0 || !drive_joint->Attribute("name") ||
        crank_joint->name != drive_joint->Attribute("name")) {
      fail(drive, "must be inside the crank's joint '" + crank_joint->name + "'");
    }
    only_attributes(drive, {"speed", "stall_torque", "free_speed", "flywheel_inertia"});
    s.Omega = checked(drive, "speed", Param::Omega, true, 0);
    {
      const int given = (attr(drive, "stall_torque") ? 1 : 0) + (attr(drive, "free_speed") ? 1 : 0) +
                        (attr(drive, "flywheel_inertia") ? 1 : 0);
      if (given > 0 && given < 3) {
        fail(drive, "a motor drive needs stall_torque, free_speed and flywheel_inertia together");
      }
      if (given == 3) {
        s.motor.torque_driven = true;
        s.motor.stall_torque = bounded(drive, "stall_torque", 0, 1e9, "in [0, 1e9] N m");
        s.motor.free_speed = bounded(drive, "free_speed", 1e-12, 1e6, "in (0, 1e6] rad/s");
        s.motor.flywheel_inertia = bounded(drive, "flywheel_inertia", 1e-12, 1e9, "in (0, 1e9] kg m^2");
      }
    }
    // Gravity along -Y (optional).
    if (const TiXmlElement* g = optional(robot, "gravity")) {
      only_attributes(g, {"g"});
      s.gravity = true;
      if (attr(g, "g")) s.g = bounded(g, "g", 1e-12, 1e3, "in (0, 1e3] m/s^2");
    }

    // The closure at B.
    const TiXmlElement* loop = unique(robot, "loop_joint");
    only_attributes(loop, {"name", "type", "boundary", "link", "slider"});
    const char* type = attr(loop, "type");
    if (!type || std::string(type) != "slider_end") {
      fail(loop, std::string("type: expected slider_end, got '") + (type ? truncate(type) : "") + "'");
    }
    if (!attr(loop, "name")) fail(loop, "missing required attribute name");
    if (const char* b = attr(loop, "boundary")) {
      const std::string v(b);
      if (v == "slider")
        s.bc = fe::BoundaryCondition::slider;
      else if (v == "pinned")
        s.bc = fe::BoundaryCondition::pinned;
      else
        fail(loop, "boundary: expected slider or pinned, got '" + truncate(v) + "'");
    }
    const char* link = attr(loop, "link");
    if (!link) fail(loop, "missing required attribute link");
    if (rod != link) fail(loop, "link: expected the flexible rod '" + rod + "', got '" + truncate(link) + "'");
    const char* slider = attr(loop, "slider");
    if (!slider) fail(loop, "missing required attribute slider");
    const urdf::LinkConstSharedPtr slider_link = urdf->getLink(slider);
    if (!slider_link) fail(loop, "slider: no link named '" + truncate(slider) + "'");
    urdf::JointConstSharedPtr guide;
    for (const auto& j : urdf->joints_) {
      if (j.second->child_link_name == slider) guide = j.second;
    }
    if (!guide || guide->type != urdf::Joint::PRISMATIC || guide->parent_link_name != urdf->getRoot()->name) {
      fail(loop, "slider: link '" + std::string(slider) + "' must hang from the root link by a prismatic joint");
    }
    require_axis(guide, 1, 0, 0, "slider guide (along +X)");
    const urdf::Vector3& g0 = guide->parent_to_joint_origin_transform.position;
    if (g0.y != 0 || g0.z != 0) {
      fail("joint '" + guide->name + "' origin xyz: the slider axis must be the X axis through O");
    }
    // Piston load (optional), inside the slider's link.
    if (const TiXmlElement* p = optional(robot, "piston_load")) {
      const TiXmlElement* holder = p->Parent() ? p->Parent()->ToElement() : nullptr;
      if (!holder || std::strcmp(holder->Value(), "link") != 0 || !holder->Attribute("name") ||
          std::string(holder->Attribute("name")) != slider) {
        fail(p, "must be a direct child of the slider's <link name=\"" + truncate(slider) + "\">");
      }
      only_attributes(p, {"gas_theta_deg", "gas_force", "friction", "friction_speed"});
      const std::vector<double> degrees = numbers(p, "gas_theta_deg");
      s.piston.gas_force = numbers(p, "gas_force");
      if (degrees.size() != s.piston.gas_force.size()) {
        fail(p, "gas_theta_deg and gas_force: expected as many angles as forces, got " +
                    std::to_string(degrees.size()) + " and " + std::to_string(s.piston.gas_force.size()));
      }
      for (size_t i = 0; i < degrees.size(); ++i) {
        const double t = degrees[i];
        s.piston.gas_theta.push_back(t * M_PI / 180);
        if (!(t >= 0 && t < 360) || (i > 0 && !(t > degrees[i - 1]))) {
          fail(p, "gas_theta_deg: expected ascending angles in [0, 360), got " + format_number(t) + " at position " +
                      std::to_string(i + 1));
        }
        if (std::abs(s.piston.gas_force[i]) > 1e9) {
          fail(p, "gas_force: expected forces in [-1e9, 1e9] N, got " + format_number(s.piston.gas_force[i]));
        }
      }
      if (attr(p, "friction")) s.piston.friction = bounded(p, "friction", 0, 10, "in [0, 10]");
      if (attr(p, "friction_speed")) {
        s.piston.friction_speed = bounded(p, "friction_speed", 1e-9, 1e3, "in (0, 1e3] m/s");
      }
    }
    if (slider_link->inertial) {
      s.slider_mass = slider_link->inertial->mass;
      if (const std::string e = range_error(Param::slider_mass, s.slider_mass); !e.empty()) {
        fail("link '" + std::string(slider) + "' <inertial><mass value>: " + e);
      }
    }
    validate(s, source_);
    return s;
  }

  void require_axis(const urdf::JointConstSharedPtr& j, double x, double y, double z, const char* what) const {
    const urdf::Vector3& a = j->axis;
    if (a.x != x || a.y != y || a.z != z) {
      fail("joint '" + j->name + "' axis: expected (" + format_number(x) + " " + format_number(y) + " " +
           format_number(z) + ") for the " + what + ", got (" + format_number(a.x) + " " + format_number(a.y) + " " +
           format_number(a.z) + ")");
    }
  }

 private:
  std::string source_;
};

}  // namespace

MechanismSpec parse_model(const std::string& xml, const std::string& source) {
  return Loader(source).parse(xml);
}

MechanismSpec load_model(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw InputError(path + ": cannot open model file: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, expected a model file");
  if (!S_ISREG(st.st_mode)) throw InputError(path + ": not a regular file");
  if (static_cast<size_t>(st.st_size) > kMaxFileBytes) {
    throw InputError(path + ": file too large: " + std::to_string(st.st_size) + " bytes (limit " +
                     std::to_string(kMaxFileBytes) + ")");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open model file");
  std::ostringstream buf;
  buf << in.rdbuf();
  return parse_model(buf.str(), path);
}

}  // namespace flexcrank::model
