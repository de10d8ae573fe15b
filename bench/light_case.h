#pragma once
// What the corotational bench programs share: the light-damping case that
// the peer's figures and the accuracy-per-node chart are for (the default
// model with beta_R = 2e-5 s and no alpha, 100 rad/s, lambda 0.2), the
// options of whole revolutions of its prescribed crank, and a runner of
// independent cases on the VM's two cores, with the thread CPU clock it
// measures them by.

#include <time.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <string>
#include <thread>
#include <vector>

#include "flexcrank/model/model_loader.h"
#include "flexcrank/simbody/corotational_run.h"

namespace flexcrank::bench {

/// The calling thread's CPU time [s] (the VM's two cores run two cases).
inline double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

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

constexpr int kSamplesPerRevolution = 200;

/// `revolutions` revolutions at the crank speed Omega from t0, sampled
/// kSamplesPerRevolution times a revolution, under CPodes at accuracy
/// `setting` or a fixed-step method at `setting` steps a revolution.
inline simbody::TransientOptions revolutions(simbody::CorotationalIntegrator method, double setting, double Omega,
                                             double t0, double revolutions) {
  simbody::TransientOptions o;
  const double T = 2 * M_PI / Omega;
  o.t_end = t0 + revolutions * T;
  o.dt = T / kSamplesPerRevolution;
  o.integration.method = method;
  if (simbody::is_fixed_step(method)) {
    o.integration.steps_per_period = static_cast<int>(setting);
  } else {
    o.accuracy = setting;
  }
  return o;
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
