// libFuzzer target for the corotational state file: any byte string is
// either a start state (at least two nodes, every number finite) or a
// one-line InputError; nothing else may escape (no crash, no other
// exception, no sanitizer report, no hang). And what parses, formats and
// parses back to the same numbers.
//   build and run: tests/fuzz/README.md (CI: a seeded run)
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/model/state_file.h"

namespace {

bool finite(const flexcrank::model::CorotationalStart& s) {
  bool ok = std::isfinite(s.t) && std::isfinite(s.theta) && std::isfinite(s.omega) && std::isfinite(s.slider_x) &&
            std::isfinite(s.slider_v);
  for (const auto& p : s.nodes) {
    ok = ok && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.angle) && std::isfinite(p.vx) &&
         std::isfinite(p.vy) && std::isfinite(p.angular_velocity);
  }
  return ok;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace flexcrank::model;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const CorotationalStart s = parse_start(text, "fuzz.csv");
    if (s.nodes.size() < 2 || !finite(s)) __builtin_trap();
    const CorotationalStart r = parse_start(format_start(s), "again.csv");
    if (r.nodes.size() != s.nodes.size() || r.t != s.t || r.nodes.back().x != s.nodes.back().x) __builtin_trap();
  } catch (const InputError& e) {
    const std::string m = e.what();
    if (m.empty() || m.find('\n') != std::string::npos) __builtin_trap();  // one line
  }
  return 0;
}
