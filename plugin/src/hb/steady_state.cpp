#include "flexcrank/hb/steady_state.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "flexcrank/hb/fourier.h"

namespace flexcrank::hb {

PeriodicSolution derived_outputs(const mechanism::PeriodicModel& model, const PeriodicSolution& x) {
  const int H = x.harmonics;
  const int n_nodes = model.mesh().nodes();
  std::vector<std::string> names = {"v_" + std::to_string(n_nodes), "D_B"};
  const int tip = model.dofs().tip_u;
  // The products tan(phi) u and u / cos(phi) have the kinematics' series
  // shifted by up to H: alias-free onto harmonics <= H needs n >= 2H + margin,
  // i.e. J = 2H.
  const int n = alias_free_samples(model.kinematics().lambda(), 2 * H, 64);
  Eigen::MatrixXd samples = Eigen::MatrixXd::Zero(n, 2);
  if (tip >= 0) {
    const Eigen::VectorXd u = x.at_samples(n).col(tip);
    for (int i = 0; i < n; ++i) {
      const mechanism::RigidMotion m = model.kinematics().exact(2.0 * M_PI * i / n);
      samples(i, 0) = m.tau * u(i);
      samples(i, 1) = u(i) / std::cos(m.phi);
    }
  }
  return fit_periodic(samples, H, std::move(names));
}

int default_floquet_steps(const mechanism::PeriodicModel& model, double Omega) {
  const double T = 2.0 * M_PI / Omega;
  const double a = model.options().rayleigh_alpha, b = model.options().rayleigh_beta;
  const Eigen::VectorXd w = model.natural_frequencies();
  double slowest = INFINITY, rate = 0;  // least decay rate, and what to resolve
  for (int k = 0; k < w.size(); ++k) {
    const double sigma = 0.5 * (a + b * w(k) * w(k));
    // Underdamped: decay sigma, oscillation w. Overdamped: slow real root.
    const bool over = sigma > w(k);
    const double decay = over ? w(k) * w(k) / (sigma + std::sqrt(sigma * sigma - w(k) * w(k))) : sigma;
    if (decay < slowest) {
      slowest = decay;
      rate = over ? decay : w(k);
    }
  }
  if (slowest * T > -std::log(kDefaultFloquetTolerance)) return 32;
  return initial_floquet_steps(rate, T);
}

int resolved_harmonics(const mechanism::PeriodicModel& model, const SteadyStateOptions& o) {
  return o.harmonics > 0 ? o.harmonics : default_harmonics(model.kinematics().lambda());
}

SteadyState solve_steady_state(const HarmonicBalance& hb, double Omega, const SteadyStateOptions& o) {
  SteadyState s;
  s.Omega = Omega;
  s.hb = hb.solve(Omega);
  if (s.hb.status != HbStatus::ok) return s;
  s.derived = derived_outputs(hb.model(), s.hb.solution);
  if (o.stability) {
    const mechanism::PeriodicModelAtSpeed sys(hb.model(), Omega, o.kinematics);
    const int steps = o.floquet_steps > 0 ? o.floquet_steps : default_floquet_steps(hb.model(), Omega);
    s.floquet = floquet(sys.homogeneous(), steps);
    s.has_floquet = true;
  }
  return s;
}

}  // namespace flexcrank::hb
