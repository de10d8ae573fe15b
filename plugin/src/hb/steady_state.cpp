#include "flexcrank/hb/steady_state.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "flexcrank/hb/fourier.h"

namespace flexcrank::hb {

namespace {

// Fills the nodal vector of every column of x (independent dofs; the
// slider end's v from the rigid motion's tan(phi) of that column).
void expand_columns(const mechanism::PeriodicModel& model, const Eigen::Ref<const Eigen::MatrixXd>& x,
                    const mechanism::RigidMotion* motion, Eigen::MatrixXd& q) {
  const fe::DofMap& dofs = model.dofs();
  q.setZero(model.mesh().dofs(), x.cols());
  for (int j = 0; j < dofs.size(); ++j) q.row(dofs.full_index[static_cast<size_t>(j)]) = x.row(j);
  if (dofs.tip_u < 0) return;
  for (Eigen::Index i = 0; i < x.cols(); ++i) q(dofs.tip_v_full, i) = motion[i].tau * x(dofs.tip_u, i);
}

// The derived outputs from a sample's independent dofs, its shortening f
// and largest slope.
DerivedAt derived_from(const mechanism::PeriodicModel& model, double u, const mechanism::RigidMotion& m, double f,
                       double max_slope) {
  DerivedAt d;
  d.max_slope = max_slope;
  if (model.dofs().tip_u < 0) return d;  // pinned: B stays at its rigid place
  d.v_B = m.tau * u;
  d.D_B = u / std::cos(m.phi);
  d.D_B_total = (u - f) / std::cos(m.phi);
  return d;
}

// The exact rigid motion at the n sample angles 2 pi i / n, cached per
// thread for the last (n, r, L): a sweep asks for the same at every point.
const std::vector<mechanism::RigidMotion>& sample_motions(const mechanism::SliderCrankKinematics& k, int n) {
  thread_local std::vector<mechanism::RigidMotion> table;
  thread_local double r = -1, L = -1;
  if (static_cast<int>(table.size()) == n && r == k.r() && L == k.L()) return table;
  table.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) table[static_cast<size_t>(i)] = k.exact(2.0 * M_PI * i / n);
  r = k.r();
  L = k.L();
  return table;
}

}  // namespace

DerivedAt derived_at(const mechanism::PeriodicModel& model, const Eigen::Ref<const Eigen::VectorXd>& x, double theta) {
  const mechanism::RigidMotion m = model.kinematics().exact(theta);
  Eigen::MatrixXd q;
  expand_columns(model, x, &m, q);
  const fe::RodMesh::Shortening s = model.mesh().foreshortening(q.col(0));
  return derived_from(model, model.dofs().tip_u < 0 ? 0.0 : x(model.dofs().tip_u), m, s.f, s.max_slope);
}

PeriodicSolution derived_outputs(const mechanism::PeriodicModel& model, const PeriodicSolution& x, double* max_slope) {
  const int H = x.harmonics;
  std::vector<std::string> names = {"v_" + std::to_string(model.mesh().nodes()), "D_B", "D_B_total"};
  // u / cos(phi) has the kinematics' series shifted by up to H, f / cos(phi)
  // by up to 2H: alias-free onto harmonics <= H needs J = 3H.
  const int n = alias_free_samples(model.kinematics().lambda(), 3 * H, 64);
  const Eigen::MatrixXd xs = x.at_samples(n).transpose();  // a sample per column
  const std::vector<mechanism::RigidMotion>& motion = sample_motions(model.kinematics(), n);
  thread_local Eigen::MatrixXd q;  // nodal vectors, reused from call to call
  thread_local Eigen::VectorXd f, slopes;
  expand_columns(model, xs, motion.data(), q);
  model.mesh().foreshortening_of_columns(q, f, slopes);
  const int tip_u = model.dofs().tip_u;
  Eigen::MatrixXd samples(n, 3);
  for (int i = 0; i < n; ++i) {
    const DerivedAt d =
        derived_from(model, tip_u < 0 ? 0.0 : xs(tip_u, i), motion[static_cast<size_t>(i)], f(i), slopes(i));
    samples.row(i) << d.v_B, d.D_B, d.D_B_total;
  }
  if (max_slope != nullptr) *max_slope = n > 0 ? slopes.maxCoeff() : 0.0;
  return fit_periodic(samples, H, std::move(names));
}

Eigen::VectorXd amplitudes(const PeriodicSolution& x, const PeriodicSolution& derived) {
  const Eigen::VectorXd a = x.amplitude(), d = derived.amplitude();
  Eigen::VectorXd all(a.size() + d.size());
  all << a, d;
  return all;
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
  s.derived = derived_outputs(hb.model(), s.hb.solution, &s.max_slope);
  if (o.stability) {
    const mechanism::PeriodicModelAtSpeed sys(hb.model(), Omega, o.kinematics);
    const int steps = o.floquet_steps > 0 ? o.floquet_steps : default_floquet_steps(hb.model(), Omega);
    s.floquet = floquet(sys.homogeneous(), steps);
    s.has_floquet = true;
  }
  return s;
}

}  // namespace flexcrank::hb
