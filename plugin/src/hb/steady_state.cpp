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
    for (int i = 0; i < n; ++i) {
      const double th = 2.0 * M_PI * i / n;
      const double u = x.at(th)(tip);
      const mechanism::RigidMotion m = model.kinematics().exact(th);
      samples(i, 0) = m.tau * u;
      samples(i, 1) = u / std::cos(m.phi);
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

TargetChoice choose_for_target_error(const fe::BeamSection& section, const mechanism::SliderCrankKinematics& k,
                                     const mechanism::PeriodicModelOptions& options, double Omega,
                                     mechanism::Kinematics kinematics, double tolerance) {
  return choose_for_target_error(section, {TargetCase{k, options, Omega}}, kinematics, tolerance);
}

TargetChoice choose_for_target_error(const fe::BeamSection& section, const std::vector<TargetCase>& cases,
                                     mechanism::Kinematics kinematics, double tolerance) {
  if (cases.empty()) throw std::invalid_argument("target error: no case");
  TargetChoice c;
  // The response's harmonics fall in pairs like ~1.7 rho^(2 ceil(H/2))
  // (measured: flexcrank workprecision), so truncation after H costs about
  // 2 rho^H: smallest H with that below tolerance / 2 (the largest lambda
  // decides).
  for (const TargetCase& tc : cases) {
    const double lambda = tc.kinematics.lambda(), rho = lambda / (1 + std::sqrt(1 - lambda * lambda));
    const int H = default_harmonics(lambda, rho * tolerance / 4);
    if (H >= c.harmonics) {
      c.harmonics = H;
      c.truncation_error = std::max(c.truncation_error, 2 * std::pow(rho, H));
    }
  }
  auto model = [&](const TargetCase& tc, int n, int modes) {
    mechanism::PeriodicModelOptions mo = tc.options;
    mo.modes = modes;
    return mechanism::PeriodicModel(fe::RodMesh(section, tc.kinematics.L(), n), tc.kinematics, mo);
  };
  // psi_1's harmonic amplitudes of a model at one speed.
  auto psi1 = [&](const mechanism::PeriodicModel& m, double Omega) {
    const HbResult r = HarmonicBalance(m, kinematics, c.harmonics).solve(Omega);
    if (r.status != HbStatus::ok) {
      throw std::runtime_error("target error: harmonic balance failed on " + std::to_string(m.mesh().elements()) +
                               " elements");
    }
    return Eigen::VectorXd(r.solution.harmonic_amplitudes().col(r.solution.find("psi_1")));
  };
  // Per case: a[j] is mesh 2^j. Each solved triple (m, 2m, 4m) gives the
  // order p and the error C n^-p of all three meshes: m: d1 / (1 - 2^-p),
  // 2m: d1 / (2^p - 1), 4m: d2 / (2^p - 1) (d1 = |a_m - a_2m|,
  // d2 = |a_2m - a_4m|). The cheapest mesh that passes wins; over the
  // cases, the finest of those.
  struct PerCase {
    int elements = 0;
    double error = 0, order = 0;  // of `elements`
  };
  std::vector<PerCase> per(cases.size());
  for (size_t w = 0; w < cases.size(); ++w) {
    const TargetCase& tc = cases[w];
    std::vector<Eigen::VectorXd> a = {psi1(model(tc, 1, 0), tc.Omega), psi1(model(tc, 2, 0), tc.Omega)};
    bool met = false;
    for (int M = 4; M <= 64 && !met; M *= 2) {
      a.push_back(psi1(model(tc, M, 0), tc.Omega));
      const size_t j = a.size() - 3;
      const double d1 = (a[j] - a[j + 1]).cwiseAbs().maxCoeff(), d2 = (a[j + 1] - a[j + 2]).cwiseAbs().maxCoeff();
      const double scale = a[j + 2].cwiseAbs().maxCoeff();
      const double p = d2 > 0 && d1 > 0 ? std::clamp(std::log2(d1 / d2), 1.0, 6.0) : 6.0;
      const double q = std::pow(2.0, p);
      const double estimate[3] = {d1 / (1 - 1 / q) / scale, d1 / (q - 1) / scale, d2 / (q - 1) / scale};
      for (int i = 0; i < 3 && !met; ++i) {
        per[w] = {(M / 4) << i, estimate[i], p};
        met = estimate[i] <= tolerance / 2;
      }
    }
    if (!met) {
      c.elements = per[w].elements;
      c.discretization_error = per[w].error;
      c.order = per[w].order;
      return c;  // met = false
    }
    if (per[w].elements >= c.elements) {
      c.elements = per[w].elements;
      c.order = per[w].order;
    }
  }
  c.met = true;
  // Each case's estimate carried to the common (finest) mesh: C n^-p.
  std::vector<double> slack(cases.size());
  for (size_t w = 0; w < cases.size(); ++w) {
    const double e = per[w].error * std::pow(double(per[w].elements) / c.elements, per[w].order);
    c.discretization_error = std::max(c.discretization_error, e);
    slack[w] = tolerance / 2 - e;
  }
  // Modal reduction: the fewest modes meeting every case's slack, if that
  // model has fewer coordinates than the full one (in every case).
  std::vector<Eigen::VectorXd> reference;
  std::vector<int> full_size;
  for (const TargetCase& tc : cases) {
    const mechanism::PeriodicModel full = model(tc, c.elements, 0);
    full_size.push_back(full.size());
    reference.push_back(psi1(full, tc.Omega));
  }
  c.coordinates = *std::max_element(full_size.begin(), full_size.end());
  for (int modes = 1; modes < 3 * c.elements - 1; ++modes) {
    bool ok = true, smaller = true;
    double worst = 0;
    int size = 0;
    for (size_t w = 0; w < cases.size() && ok && smaller; ++w) {
      const mechanism::PeriodicModel m = model(cases[w], c.elements, modes);
      size = std::max(size, m.size());
      smaller = m.size() < full_size[w];
      if (!smaller) break;
      const double err =
          (psi1(m, cases[w].Omega) - reference[w]).cwiseAbs().maxCoeff() / reference[w].cwiseAbs().maxCoeff();
      worst = std::max(worst, err);
      ok = err <= slack[w];
    }
    if (!smaller) break;
    if (ok) {
      c.modes = modes;
      c.reduction_error = worst;
      c.coordinates = size;
      break;
    }
  }
  return c;
}

}  // namespace flexcrank::hb
