#pragma once
// What the corotational bench programs share: the light-damping case that
// the peer's figures and the accuracy-per-node chart are for (the default
// model with beta_R = 2e-5 s and no alpha, 100 rad/s, lambda 0.2), and a
// runner of independent cases on the VM's two cores.

#include <atomic>
#include <cstddef>
#include <string>
#include <thread>
#include <vector>

#include "flexcrank/model/model_loader.h"

namespace flexcrank::bench {

inline model::MechanismSpec light_case(int elements, double E_factor = 1) {
  model::MechanismSpec s = model::load_model(std::string(FLEXCRANK_MODELS_DIR) + "/fung_chen_1997.urdf");
  s.E *= E_factor;
  s.elements = elements;
  s.Omega = 100;
  s.r = 0.2 * s.L;
  s.rayleigh_alpha = 0;
  s.rayleigh_beta = 2e-5;
  return s;
}

/// run(case) for every case, on this thread and one more, each taking the
/// next case not yet taken (list the longest first).
template <class Case, class Run>
void run_on_two_threads(std::vector<Case>& cases, Run run) {
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i = next++; i < cases.size(); i = next++) run(cases[i]);
  };
  std::thread t(worker);
  worker();
  t.join();
}

}  // namespace flexcrank::bench
