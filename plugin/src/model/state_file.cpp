#include "flexcrank/model/state_file.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <ostream>
#include <sstream>

#include "flexcrank/model/mechanism_spec.h"

namespace flexcrank::model {
namespace {

double field(const std::vector<std::string>& f, size_t i, const std::string& where) {
  const char* b = f[i].c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(b, &end);
  if (end == b || *end != '\0' || !std::isfinite(v)) {
    throw InputError(where + ": expected a finite number, got '" + f[i].substr(0, 40) + "'");
  }
  return v;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) {
    const size_t a = cell.find_first_not_of(" \t\r"), b = cell.find_last_not_of(" \t\r");
    f.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
  }
  return f;
}

// The slot of node index f[i] in `nodes` (grown to it; `seen` marks the
// nodes read): refuses a bad index and a node given twice.
fe::PlanarNode& node_slot(const std::vector<std::string>& f, size_t i, const std::string& where,
                          std::vector<fe::PlanarNode>& nodes, std::vector<bool>& seen, const std::string& of) {
  const double v = field(f, i, where);
  if (v != std::floor(v) || v < 0 || v > 100000) throw InputError(where + ": bad node index " + f[i]);
  const size_t k = static_cast<size_t>(v);
  if (k >= nodes.size()) {
    nodes.resize(k + 1);
    seen.resize(k + 1, false);
  }
  if (seen[k]) throw InputError(where + ": node " + f[i] + of + " given twice");
  seen[k] = true;
  return nodes[k];
}

// Fields f[first .. first + 5] into p.
void read_node(const std::vector<std::string>& f, size_t first, const std::string& where, fe::PlanarNode& p) {
  double* v[6] = {&p.x, &p.y, &p.angle, &p.vx, &p.vy, &p.angular_velocity};
  for (size_t j = 0; j < 6; ++j) *v[j] = field(f, first + j, where);
}

void write_node(std::ostream& os, const fe::PlanarNode& p) {
  os << p.x << "," << p.y << "," << p.angle << "," << p.vx << "," << p.vy << "," << p.angular_velocity << "\n";
}

// Refuses a record whose key is not in `keys` (with its field counts), or
// that has another count.
void check_count(const std::vector<std::string>& f, const std::string& where,
                 std::initializer_list<std::pair<const char*, size_t>> keys, const char* expected) {
  for (const auto& [key, want] : keys) {
    if (f[0] != key) continue;
    if (f.size() == want) return;
    throw InputError(where + ": " + key + " takes " + std::to_string(want - 1) + " values, got " +
                     std::to_string(f.size() - 1));
  }
  throw InputError(where + ": unknown record '" + f[0].substr(0, 40) + "' (expected " + expected + ")");
}

// One record of the file into `s` (`seen` marks the nodes read).
void parse_record(const std::vector<std::string>& f, const std::string& where, CorotationalStart& s,
                  std::vector<bool>& seen) {
  check_count(f, where, {{"t", 2}, {"crank", 3}, {"slider", 3}, {"node", 8}}, "t, crank, node, slider");
  const std::string& key = f[0];
  if (key == "t") {
    s.t = field(f, 1, where);
  } else if (key == "crank") {
    s.theta = field(f, 1, where);
    s.omega = field(f, 2, where);
  } else if (key == "slider") {
    s.has_slider = true;
    s.slider_x = field(f, 1, where);
    s.slider_v = field(f, 2, where);
  } else {
    read_node(f, 2, where, node_slot(f, 1, where, s.nodes, seen, ""));
  }
}

// A line's fields without its comment: none for a blank or comment line.
std::vector<std::string> record_fields(const std::string& line) {
  std::vector<std::string> f = split(line.substr(0, line.find('#')));
  if (f.size() == 1 && f[0].empty()) f.clear();
  return f;
}

// Calls record(fields, where) for every record after the header
// `<header>,1`; returns whether the header was there.
template <class Record>
bool for_each_record(const std::string& text, const std::string& source, const std::string& header, Record record) {
  std::istringstream in(text);
  std::string line;
  bool has_header = false;
  for (int row = 1; std::getline(in, line); ++row) {
    const std::string where = source + ": line " + std::to_string(row);
    const std::vector<std::string> f = record_fields(line);
    if (f.empty()) continue;
    if (!has_header) {
      if (f.size() != 2 || f[0] != header || f[1] != "1") {
        throw InputError(where + ": expected the header '" + header + ",1'");
      }
      has_header = true;
      continue;
    }
    record(f, where);
  }
  return has_header;
}

// Refuses a node list with a gap or fewer than 2 nodes.
void check_nodes(const std::vector<bool>& seen, const std::string& source, const std::string& of) {
  for (size_t i = 0; i < seen.size(); ++i) {
    if (!seen[i]) throw InputError(source + ": node " + std::to_string(i) + of + " missing");
  }
  if (seen.size() < 2) throw InputError(source + ": expected at least 2 nodes" + of);
}

}  // namespace

std::string format_start(const CorotationalStart& s) {
  std::ostringstream os;
  os.precision(17);
  os << "flexcrank-corotational-state,1\n# SI units, Ground frame; node: i,x,y,angle,vx,vy,angular_velocity\n";
  os << "t," << s.t << "\ncrank," << s.theta << "," << s.omega << "\n";
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    os << "node," << i << ",";
    write_node(os, s.nodes[i]);
  }
  if (s.has_slider) os << "slider," << s.slider_x << "," << s.slider_v << "\n";
  return os.str();
}

CorotationalStart parse_start(const std::string& text, const std::string& source) {
  CorotationalStart s;
  std::vector<bool> seen;
  bool has_t = false, has_crank = false;
  const bool header = for_each_record(text, source, "flexcrank-corotational-state",
                                      [&](const std::vector<std::string>& f, const std::string& where) {
                                        parse_record(f, where, s, seen);
                                        has_t = has_t || f[0] == "t";
                                        has_crank = has_crank || f[0] == "crank";
                                      });
  if (!header || !has_t || !has_crank) throw InputError(source + ": expected the header, a t and a crank record");
  check_nodes(seen, source, "");
  return s;
}

bool is_corotational_state(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = record_fields(line);
    if (!f.empty()) return f[0] == "flexcrank-corotational-state";
  }
  return false;
}

bool state_file_name(const std::string& name) {
  if (name.empty() || name.front() == ' ' || name.back() == ' ') return false;
  for (const char c : name) {
    if (c == ',' || c == '#' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return false;
  }
  return true;
}

namespace {

void check_name(const std::string& name, const char* what) {
  if (!state_file_name(name)) {
    throw InputError(std::string("state file: ") + what + " '" + name.substr(0, 40) +
                     "' cannot be written (a name with a comma, '#', a control character or a blank at an end)");
  }
}

// The beam of `link` in s (added at its first node record; `seen` grows with it).
MechanismState::Beam& beam_of(MechanismState& s, std::vector<std::vector<bool>>& seen, const std::string& link) {
  for (size_t k = 0; k < s.beams.size(); ++k) {
    if (s.beams[k].link == link) return s.beams[k];
  }
  s.beams.push_back({link, {}});
  seen.emplace_back();
  return s.beams.back();
}

void parse_mechanism_record(const std::vector<std::string>& f, const std::string& where, MechanismState& s,
                            std::vector<std::vector<bool>>& seen, bool& has_t) {
  check_count(f, where, {{"t", 2}, {"joint", 4}, {"node", 9}}, "t, joint, node");
  if (f[0] == "t") {
    if (has_t) throw InputError(where + ": t given twice");
    has_t = true;
    s.t = field(f, 1, where);
    return;
  }
  if (!state_file_name(f[1])) throw InputError(where + ": expected a name, got '" + f[1].substr(0, 40) + "'");
  if (f[0] == "joint") {
    for (const MechanismState::Joint& j : s.joints) {
      if (j.name == f[1]) throw InputError(where + ": joint '" + f[1] + "' given twice");
    }
    s.joints.push_back({f[1], field(f, 2, where), field(f, 3, where)});
    return;
  }
  MechanismState::Beam& b = beam_of(s, seen, f[1]);
  std::vector<bool>& marks = seen[static_cast<size_t>(&b - s.beams.data())];
  read_node(f, 3, where, node_slot(f, 2, where, b.nodes, marks, " of link '" + f[1] + "'"));
}

}  // namespace

std::string format_mechanism_state(const MechanismState& s) {
  std::ostringstream os;
  os.precision(17);
  os << "flexcrank-mechanism-state,1\n# SI units; joint: name,q,u (a pin's angle about its axis, a slider's "
        "travel); node: link,i,x,y,angle,vx,vy,angular_velocity in Ground\n";
  os << "t," << s.t << "\n";
  for (const MechanismState::Joint& j : s.joints) {
    check_name(j.name, "joint");
    os << "joint," << j.name << "," << j.q << "," << j.u << "\n";
  }
  for (const MechanismState::Beam& b : s.beams) {
    check_name(b.link, "link");
    for (size_t i = 0; i < b.nodes.size(); ++i) {
      os << "node," << b.link << "," << i << ",";
      write_node(os, b.nodes[i]);
    }
  }
  return os.str();
}

MechanismState parse_mechanism_state(const std::string& text, const std::string& source) {
  MechanismState s;
  std::vector<std::vector<bool>> seen;  // per beam
  bool has_t = false;
  const bool header = for_each_record(text, source, "flexcrank-mechanism-state",
                                      [&](const std::vector<std::string>& f, const std::string& where) {
                                        parse_mechanism_record(f, where, s, seen, has_t);
                                      });
  if (!header || !has_t) throw InputError(source + ": expected the header and a t record");
  for (size_t k = 0; k < s.beams.size(); ++k) check_nodes(seen[k], source, " of link '" + s.beams[k].link + "'");
  return s;
}

}  // namespace flexcrank::model
