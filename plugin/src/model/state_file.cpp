#include "flexcrank/model/state_file.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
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

// One record of the file into `s` (`seen` marks the nodes read).
void parse_record(const std::vector<std::string>& f, const std::string& where, CorotationalStart& s,
                  std::vector<bool>& seen) {
  const std::string& key = f[0];
  const size_t want = key == "t" ? 2 : key == "crank" || key == "slider" ? 3 : key == "node" ? 8 : 0;
  if (want == 0)
    throw InputError(where + ": unknown record '" + key.substr(0, 40) + "' (expected t, crank, node, slider)");
  if (f.size() != want) {
    throw InputError(where + ": " + key + " takes " + std::to_string(want - 1) + " values, got " +
                     std::to_string(f.size() - 1));
  }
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
    const double i = field(f, 1, where);
    if (i != std::floor(i) || i < 0 || i > 100000) throw InputError(where + ": bad node index " + f[1]);
    const size_t k = static_cast<size_t>(i);
    if (k >= s.nodes.size()) {
      s.nodes.resize(k + 1);
      seen.resize(k + 1, false);
    }
    if (seen[k]) throw InputError(where + ": node " + f[1] + " given twice");
    seen[k] = true;
    fe::PlanarNode& p = s.nodes[k];
    double* v[6] = {&p.x, &p.y, &p.angle, &p.vx, &p.vy, &p.angular_velocity};
    for (size_t j = 0; j < 6; ++j) *v[j] = field(f, j + 2, where);
  }
}

}  // namespace

std::string format_start(const CorotationalStart& s) {
  std::ostringstream os;
  os.precision(17);
  os << "flexcrank-corotational-state,1\n# SI units, Ground frame; node: i,x,y,angle,vx,vy,angular_velocity\n";
  os << "t," << s.t << "\ncrank," << s.theta << "," << s.omega << "\n";
  for (size_t i = 0; i < s.nodes.size(); ++i) {
    const fe::PlanarNode& p = s.nodes[i];
    os << "node," << i << "," << p.x << "," << p.y << "," << p.angle << "," << p.vx << "," << p.vy << ","
       << p.angular_velocity << "\n";
  }
  if (s.has_slider) os << "slider," << s.slider_x << "," << s.slider_v << "\n";
  return os.str();
}

CorotationalStart parse_start(const std::string& text, const std::string& source) {
  CorotationalStart s;
  std::vector<bool> seen;
  std::istringstream in(text);
  std::string line;
  bool header = false, has_t = false, has_crank = false;
  for (int row = 1; std::getline(in, line); ++row) {
    const std::string where = source + ": line " + std::to_string(row);
    line = line.substr(0, line.find('#'));
    const std::vector<std::string> f = split(line);
    if (f.empty() || (f.size() == 1 && f[0].empty())) continue;
    if (!header) {
      if (f.size() != 2 || f[0] != "flexcrank-corotational-state" || f[1] != "1") {
        throw InputError(where + ": expected the header 'flexcrank-corotational-state,1'");
      }
      header = true;
      continue;
    }
    parse_record(f, where, s, seen);
    has_t = has_t || f[0] == "t";
    has_crank = has_crank || f[0] == "crank";
  }
  if (!header || !has_t || !has_crank) throw InputError(source + ": expected the header, a t and a crank record");
  for (size_t i = 0; i < seen.size(); ++i) {
    if (!seen[i]) throw InputError(source + ": node " + std::to_string(i) + " missing");
  }
  if (s.nodes.size() < 2) throw InputError(source + ": expected at least 2 nodes");
  return s;
}

}  // namespace flexcrank::model
