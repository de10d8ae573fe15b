// libFuzzer target for both state files (the corotational slider-crank's
// and any planar mechanism's): any byte string is, for each parser, either
// a start state (at least two nodes per beam, every number finite, every
// name writable) or a one-line InputError; nothing else may escape (no
// crash, no other exception, no sanitizer report, no hang). And what
// parses, formats and parses back to the same numbers, and is told apart by
// is_corotational_state (which picks the parser `mechanism --start` uses).
//   build and run: tests/fuzz/README.md (CI: a seeded run)
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/model/state_file.h"

namespace {

bool finite(const flexcrank::fe::PlanarNode& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.angle) && std::isfinite(p.vx) &&
         std::isfinite(p.vy) && std::isfinite(p.angular_velocity);
}

bool finite(const flexcrank::model::CorotationalStart& s) {
  bool ok = std::isfinite(s.t) && std::isfinite(s.theta) && std::isfinite(s.omega) && std::isfinite(s.slider_x) &&
            std::isfinite(s.slider_v);
  for (const auto& p : s.nodes) ok = ok && finite(p);
  return ok;
}

// A mechanism state as the parser promises it.
bool well_formed(const flexcrank::model::MechanismState& s) {
  bool ok = std::isfinite(s.t);
  for (const auto& j : s.joints)
    ok = ok && flexcrank::model::state_file_name(j.name) && std::isfinite(j.q) && std::isfinite(j.u);
  for (const auto& b : s.beams) {
    ok = ok && flexcrank::model::state_file_name(b.link) && b.nodes.size() >= 2;
    for (const auto& p : b.nodes) ok = ok && finite(p);
  }
  return ok;
}

// One line, not empty.
void check_message(const flexcrank::model::InputError& e) {
  const std::string m = e.what();
  if (m.empty() || m.find('\n') != std::string::npos) __builtin_trap();
}

void corotational(const std::string& text) {
  using namespace flexcrank::model;
  try {
    const CorotationalStart s = parse_start(text, "fuzz.csv");
    if (s.nodes.size() < 2 || !finite(s) || !is_corotational_state(text)) __builtin_trap();
    const CorotationalStart r = parse_start(format_start(s), "again.csv");
    if (r.nodes.size() != s.nodes.size() || r.t != s.t || r.nodes.back().x != s.nodes.back().x) __builtin_trap();
  } catch (const InputError& e) {
    check_message(e);
  }
}

void mechanism(const std::string& text) {
  using namespace flexcrank::model;
  try {
    const MechanismState s = parse_mechanism_state(text, "fuzz.csv");
    if (!well_formed(s) || is_corotational_state(text)) __builtin_trap();
    const MechanismState r = parse_mechanism_state(format_mechanism_state(s), "again.csv");
    if (r.t != s.t || r.joints.size() != s.joints.size() || r.beams.size() != s.beams.size()) __builtin_trap();
    for (size_t k = 0; k < s.joints.size(); ++k) {
      if (r.joints[k].name != s.joints[k].name || r.joints[k].q != s.joints[k].q) __builtin_trap();
    }
    for (size_t k = 0; k < s.beams.size(); ++k) {
      if (r.beams[k].nodes.size() != s.beams[k].nodes.size() ||
          r.beams[k].nodes.back().vy != s.beams[k].nodes.back().vy)
        __builtin_trap();
    }
  } catch (const InputError& e) {
    check_message(e);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  corotational(text);
  mechanism(text);
  return 0;
}
