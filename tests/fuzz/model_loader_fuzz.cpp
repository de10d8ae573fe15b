// libFuzzer target for the model loader: any byte string is either a model
// or a one-line InputError; nothing else may escape (no crash, no other
// exception, no sanitizer report, no hang).
//   build: cmake -DFLEXCRANK_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++-14 ...
//   run:   see tests/fuzz/README.md (CI: regressions/, then a seeded run)
#include <cstddef>
#include <cstdint>
#include <string>

#include "flexcrank/model/model_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const flexcrank::model::MechanismSpec s = flexcrank::model::parse_model(text, "fuzz.urdf");
    // A model that loads must be a valid engine input.
    if (!(s.r > 0 && s.r < s.L && s.elements >= 1)) __builtin_trap();
  } catch (const flexcrank::model::InputError& e) {
    const std::string m = e.what();
    if (m.empty() || m.find('\n') != std::string::npos) __builtin_trap();  // one line
  }
  return 0;
}
