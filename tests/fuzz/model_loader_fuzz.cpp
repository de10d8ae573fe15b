// libFuzzer target for the model loaders (the slider-crank's and any planar
// mechanism's, both on every input): any byte string is either a model or a
// one-line InputError; nothing else may escape (no crash, no other
// exception, no sanitizer report, no hang).
//   build: cmake -DFLEXCRANK_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++-14 ...
//   run:   see tests/fuzz/README.md (CI: regressions/, then a seeded run)
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/model/planar_mechanism.h"

namespace {

void one_line(const flexcrank::model::InputError& e) {
  const std::string m = e.what();
  if (m.empty() || m.find('\n') != std::string::npos) __builtin_trap();
}

// A planar mechanism that loads names only links it has, with finite values.
void check_planar(const flexcrank::model::PlanarMechanismSpec& s) {
  if (!(s.size > 0) || !std::isfinite(s.size) || !s.find_link(s.root)) __builtin_trap();
  for (const auto& j : s.joints) {
    if (!s.find_link(j.parent) || !s.find_link(j.child) || !std::isfinite(j.x + j.y + j.yaw)) __builtin_trap();
    if (std::abs(std::hypot(j.axis_x, j.axis_y) - 1) > 1e-12) __builtin_trap();
  }
  for (const auto& l : s.loops) {
    if (!s.find_link(l.link1) || !s.find_link(l.link2) || !std::isfinite(l.x1 + l.y1 + l.x2 + l.y2)) __builtin_trap();
  }
  for (const auto& j : s.joints) {
    if (!(j.damping >= 0 && j.friction >= 0 && j.friction_speed > 0) || !std::isfinite(j.damping + j.friction)) {
      __builtin_trap();
    }
  }
  if (s.driven) {
    if (!s.find_joint(s.drive.joint) || !std::isfinite(s.drive.speed)) __builtin_trap();
    const bool motor = s.drive.kind == flexcrank::model::PlanarDriveKind::motor;
    if (!motor && !(s.drive.speed != 0)) __builtin_trap();
    if (motor && !(s.drive.stall_effort > 0 && s.drive.free_speed > 0)) __builtin_trap();
  }
  for (const auto& l : s.links) {
    const auto& b = l.beam;
    if (l.flexible && !(b.length > 0 && b.E > 0 && b.rho > 0 && b.A > 0 && b.I > 0 && b.elements >= 1 &&
                        std::isfinite(b.length + b.E + b.rho + b.A + b.I + b.rayleigh_beta + l.mass + l.izz))) {
      __builtin_trap();
    }
  }
  for (const auto& t : s.efforts) {
    if (!s.find_joint(t.joint) || t.at.empty() || t.at.size() != t.effort.size() || !(t.period > 0)) __builtin_trap();
    for (size_t i = 0; i < t.at.size(); ++i) {
      if (!(t.at[i] >= 0 && t.at[i] < t.period) || !std::isfinite(t.effort[i])) __builtin_trap();
    }
    if (!std::isfinite(t.value(0.3 * t.period))) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const flexcrank::model::MechanismSpec s = flexcrank::model::parse_model(text, "fuzz.urdf");
    // A model that loads must be a valid engine input.
    if (!(s.r > 0 && s.r < s.L && s.elements >= 1)) __builtin_trap();
  } catch (const flexcrank::model::InputError& e) {
    one_line(e);
  }
  try {
    check_planar(flexcrank::model::parse_planar_mechanism(text, "fuzz.urdf"));
  } catch (const flexcrank::model::InputError& e) {
    one_line(e);
  }
  return 0;
}
