#include "flexcrank/simbody/corotational_run.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/simbody/integrators.h"
#include "flexcrank/simbody/planar_mechanism.h"
#include "flexcrank/simbody/planar_slider_crank.h"
#include "fourier_change.h"
#include "run_support.h"

namespace flexcrank::simbody {

namespace {

using Sample = FlexibleSliderCrank::Sample;
using Status = CorotationalRun::Status;

using internal::cpu_seconds;
using internal::fmt;

// Caps, integrator statistics, captured warnings and the first failure of
// a run over one or more integrations.
struct RunLog {
  double cpu0 = cpu_seconds(), max_cpu_s = 600;
  Status status = Status::ok;
  std::string message;
  double failure_time = 0, failure_speed = 0;
  IntegratorStats stats;

  bool fail(Status s, const std::string& why, double t) { return fail_line(s, why + " at t = " + fmt(t) + " s", t); }
  /// The same with a line that says when itself.
  bool fail_line(Status s, const std::string& line, double t) {
    if (status == Status::ok) {
      status = s;
      failure_time = t;
      message = line;
    }
    return false;
  }
  double cpu() const { return cpu_seconds() - cpu0; }
  /// Status, message, failure, statistics and CPU time into a result.
  template <class Result>
  void copy_to(Result& r) const {
    r.status = status;
    r.message = message;
    r.failure_time = failure_time;
    r.failure_speed = failure_speed;
    r.stats = stats;
    r.cpu_s = cpu();
  }
};

// A planar run's failure as a status.
Status status_of(PlanarRunFailure::Kind k) {
  using K = PlanarRunFailure::Kind;
  switch (k) {
    case K::lost_freedom:
      return Status::lost_freedom;
    case K::non_finite:
      return Status::non_finite;
    case K::stalled:
      return Status::stalled;
    case K::cpu_limit:
      return Status::cpu_limit;
    case K::friction_locked:
      return Status::friction_locked;
    case K::not_converged:
      return Status::not_converged;
    case K::singular:
      return Status::singular;
    case K::diverged:
      return Status::diverged;
    case K::integrator_failed:
      break;
  }
  return Status::integrator_failed;
}

// The Jacobian's sparsity: each coordinate in its node's block (the
// crank's before node 0, the slider's after node B), the beam's element
// reaching its nodes. Only with a prescribed crank: a torque-driven one
// moves the gas force on the far end.
void node_blocks(const FlexibleSliderCrank& m, const SimTK::State& s, PlanarRunOptions& po) {
  const int q0 = s.getQStart(m.matter().getMySubsystemIndex());
  const CorotationalBeam& rod = m.rod();
  po.alpha_blocks.assign(s.getNQ(), -1);
  auto assign = [&](const SimTK::MobilizedBody& b, int block) {
    for (int k = 0; k < b.getNumQ(s); ++k) po.alpha_blocks[q0 + b.getFirstQIndex(s) + k] = block;
  };
  for (int i = 0; i < rod.nodes(); ++i) assign(rod.node(i), i);
  if (const SimTK::MobilizedBody* slider = m.slider()) assign(*slider, rod.nodes());
  po.alpha_bandwidth = rod.element_kind() == fe::CorotationalElementKind::two_node_lumped ? 1 : 2;
}

// What ends a run in a sample, thrown as the planar run's failure:
// non-finite values, a stalled crank (its speed into the log), a node
// further than L from its rigid place.
void check_sample(const FlexibleSliderCrank& m, const Sample& x, RunLog& log) {
  using K = PlanarRunFailure::Kind;
  const std::string at = " at t = " + fmt(x.t) + " s";
  if (!std::isfinite(x.omega) || !std::isfinite(x.peak_stress) || !std::isfinite(x.crank_torque)) {
    throw PlanarRunFailure(K::non_finite, "NaN or Inf in the state" + at, x.t);
  }
  if (x.omega <= 0) {
    log.failure_speed = x.omega;
    throw PlanarRunFailure(K::stalled, "the crank stalled (speed " + fmt(x.omega) + " rad/s)" + at, x.t);
  }
  for (size_t i = 0; i < x.node_displacement.size(); ++i) {
    if (!(x.node_displacement[i].norm() <= m.nominal().L)) {
      throw PlanarRunFailure(K::diverged,
                             "the motion diverged (node " + std::to_string(i) + " is " +
                                 fmt(x.node_displacement[i].norm()) +
                                 " m from its rigid place, more than the rod's length)" + at,
                             x.t);
    }
  }
}

// One revolution's samples and its energy ledger.
struct Revolution {
  std::vector<Sample> samples;
  double residual = 0, gross = 0, duration = 0;
  SimTK::State end;  // at theta = 2 pi (k + 1), realized through Acceleration
};

// The steady state's measure of a sample: every node's (u, v) in the rigid
// rod frame, and with_speed the crank speed last.
Eigen::VectorXd rod_values(const Sample& x, bool with_speed) {
  const Eigen::Index nodes = static_cast<Eigen::Index>(x.node_displacement.size());
  Eigen::VectorXd v(2 * nodes + (with_speed ? 1 : 0));
  for (Eigen::Index i = 0; i < nodes; ++i) {
    v(2 * i) = x.node_displacement[static_cast<size_t>(i)][0];
    v(2 * i + 1) = x.node_displacement[static_cast<size_t>(i)][1];
  }
  if (with_speed) v(2 * nodes) = x.omega;
  return v;
}

// Per-revolution Fourier coefficients (internal::period_coefficients) of
// the samples' rod_values.
Eigen::MatrixXd coefficients(const std::vector<Sample>& samples, bool with_speed) {
  const Eigen::Index S = static_cast<Eigen::Index>(samples.size());
  Eigen::MatrixXd X(S, rod_values(samples.front(), with_speed).size());
  for (Eigen::Index j = 0; j < S; ++j) X.row(j) = rod_values(samples[static_cast<size_t>(j)], with_speed).transpose();
  return internal::period_coefficients(X);
}

// d: the relative change of the coefficients, displacements against their
// largest, the crank speed (with_speed: the last column) against the mean
// speed.
double difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, bool with_speed) {
  return internal::coefficient_change(a, b, with_speed ? 1 : 0);
}

void check(const CorotationalRunOptions& o) {
  if (o.periods < 0 || o.max_periods < 1 || o.samples < 4 || o.max_newton < 1 || !(o.tolerance > 0) ||
      !(o.accuracy > 0) || !(o.max_cpu_s > 0)) {
    throw std::invalid_argument(
        "run_corotational: expected periods >= 0, max_periods, max_newton >= 1, samples >= 4 and positive "
        "tolerance, accuracy and CPU limit");
  }
}

void report(const Revolution& rev, CorotationalRun& run) {
  run.mean_speed = 2 * M_PI / rev.duration;
  run.energy_balance_residual = rev.residual;
  run.gross_work = rev.gross;
  run.last_revolution = rev.samples;
}

// The planar path (run_planar_steady) for revolutions of a
// PlanarSliderCrank: its measure is the rod's (every node's (u, v) in the
// rigid rod frame, and torque-driven the crank speed), each sample checked
// (check_sample: a PlanarRunFailure from the measure) and kept.
class RodMeasure {
 public:
  RodMeasure(const FlexibleSliderCrank& m, RunLog& log) : m_(m), log_(log) {}

  Eigen::VectorXd operator()(const SimTK::State& s) {
    Sample x = m_.sample(s);
    check_sample(m_, x, log_);
    Eigen::VectorXd v = rod_values(x, m_.nominal().torque_driven);
    period_.push_back(std::move(x));
    return v;
  }

  /// After a period (S + 1 samples, its end the next one's start): its
  /// first S samples are the last revolution.
  void end_period(int S) {
    last.assign(std::make_move_iterator(period_.begin()), std::make_move_iterator(period_.begin() + S));
    period_.clear();
  }

  /// Every sample since the last period's end (a transient's all).
  std::vector<Sample> take() { return std::move(period_); }

  std::vector<Sample> last;

 private:
  const FlexibleSliderCrank& m_;
  RunLog& log_;
  std::vector<Sample> period_;
};

// The planar run's options for a run of m at `accuracy` (CPodes) or
// under generalized-alpha, measured by `rod` (which must outlive the run):
// generalized-alpha's Jacobian in the rod's node blocks.
PlanarRunOptions planar_options(const FlexibleSliderCrank& m, double accuracy,
                                const CorotationalIntegration& integration, double max_cpu_s, RodMeasure& rod) {
  PlanarRunOptions po;
  po.measure = [&rod](const SimTK::State& s) { return rod(s); };
  po.accuracy = accuracy;
  po.max_cpu_s = max_cpu_s;
  po.capture_warnings = true;
  po.every_step = false;  // the balance over the samples (planar_mechanism.h: 24% cheaper)
  if (is_fixed_step(integration.method)) {
    po.integrator = integration.method == CorotationalIntegrator::radau ? kRadau : kGeneralizedAlpha;
    po.alpha = integration;
    if (!m.nominal().torque_driven) node_blocks(m, m.system().getDefaultState(), po);  // the layout only
  } else {
    po.integrator = "cpodes";
  }
  return po;
}

// The run's CPU cap reached at t, into the log: false.
bool capped(RunLog& log, double t) {
  return log.fail(Status::cpu_limit, "CPU limit of " + fmt(log.max_cpu_s) + " s reached", t);
}

// A planar run's failure into the log.
bool fail(RunLog& log, const PlanarRunFailure& e) {
  if (e.kind == PlanarRunFailure::Kind::cpu_limit) return capped(log, e.t);  // its cap was what the run had left
  return log.fail_line(status_of(e.kind), e.what(), e.t);
}

// What a planar run may still spend of the run's CPU cap; false and the
// failure in the log when nothing is left.
bool cpu_left(RunLog& log, double t, double& left) {
  left = log.max_cpu_s - log.cpu();
  return left > 0 || capped(log, t);
}

// The rod's measure as the planar steady state's change (by_measure), its
// failures in revolutions.
PlanarSteadyOptions rod_steady_options(const FlexibleSliderCrank& m) {
  PlanarSteadyOptions so;
  so.by_measure = true;
  so.measure_speeds = m.nominal().torque_driven ? 1 : 0;
  so.period_noun = "revolutions";
  return so;
}

// Revolutions of a PlanarSliderCrank by run_planar_steady (its periods are
// the crank's turns) from `start` (at theta = 0), until the estimate meets
// the tolerance; mu observed, or the given one (shooting's monodromy). Its
// revolutions add to run's, its result and failures into run and log.
void by_planar_periods(const PlanarSliderCrank& m, const CorotationalRunOptions& o, RunLog& log, CorotationalRun& run,
                       const SimTK::State& start, double known_mu) {
  const bool observe = !std::isfinite(known_mu);
  if (observe) run.multiplier_source = "observed contraction";
  double left = 0;
  if (!cpu_left(log, start.getTime(), left)) return;
  RodMeasure rod(m, log);
  PlanarRunOptions po = planar_options(m, o.accuracy, o.integration, left, rod);
  po.samples = o.samples;
  PlanarSteadyOptions so = rod_steady_options(m);
  const int before = run.revolutions;
  so.tolerance = o.tolerance;
  so.max_periods = std::max(o.max_periods - before, 2);
  so.periods = o.periods;
  so.known_multiplier = known_mu;
  so.on_period = [&](int done, int most) {
    rod.end_period(o.samples);
    run.revolutions = before + done;
    if (o.on_revolution) o.on_revolution(before + done, before + most);
  };
  try {
    const PlanarRun r = run_planar_steady(m.mechanism(), po, so, start);
    run.mean_speed = 2 * M_PI / r.steady.period;
    run.energy_balance_residual = r.energy_balance_residual;
    run.gross_work = r.gross_work;
    run.last_revolution = std::move(rod.last);
    if (r.steady.periods >= 2) run.difference = r.steady.change;
    // Observed from two changes.
    run.floquet_multiplier = !observe ? known_mu : r.steady.periods >= 3 ? r.steady.multiplier : NAN;
    run.steady_error_estimate = r.steady.error_estimate;
    add_stats(log.stats, r.stats);
  } catch (const PlanarRunFailure& e) {
    fail(log, e);
  }
}

// One revolution of a PlanarSliderCrank from `start` (theta = 0) by
// run_planar_steady, its samples and ledger into rev.
bool planar_revolution(const PlanarSliderCrank& m, const CorotationalRunOptions& o, RunLog& log,
                       const SimTK::State& start, Revolution& rev) {
  double left = 0;
  if (!cpu_left(log, start.getTime(), left)) return false;
  RodMeasure rod(m, log);
  PlanarRunOptions po = planar_options(m, o.accuracy, o.integration, left, rod);
  po.samples = o.samples;
  PlanarSteadyOptions so = rod_steady_options(m);
  so.periods = 1;
  so.on_period = [&](int, int) { rod.end_period(o.samples); };
  try {
    const PlanarRun r = run_planar_steady(m.mechanism(), po, so, start);
    add_stats(log.stats, r.stats);
    rev.samples = std::move(rod.last);
    rev.residual = r.energy_balance_residual;
    rev.gross = r.gross_work;
    rev.duration = r.steady.period;
    rev.end = r.final_state;
    m.system().realize(rev.end, SimTK::Stage::Acceleration);  // a copy's caches are not trusted
    return true;
  } catch (const PlanarRunFailure& e) {
    return fail(log, e);
  }
}

// A transient of a PlanarSliderCrank by run_planar_mechanism: its samples
// equally spaced from the start to t_end, at most dt apart.
void by_planar_transient(const PlanarSliderCrank& m, const SimTK::State& start, const TransientOptions& o, RunLog& log,
                         TransientRun& run) {
  RodMeasure rod(m, log);
  PlanarRunOptions po = planar_options(m, o.accuracy, o.integration, o.max_cpu_s, rod);
  po.t_end = o.t_end;
  po.samples = std::max(1, static_cast<int>(std::ceil((o.t_end - start.getTime()) / o.dt - 1e-9)));
  try {
    const PlanarRun r = run_planar_mechanism(m.mechanism(), po, start);
    run.history = rod.take();
    run.final_state = r.final_state;
    m.system().realize(run.final_state, SimTK::Stage::Acceleration);  // a copy's caches are not trusted
    run.energy_balance_residual = r.energy_balance_residual;
    run.gross_work = r.gross_work;
    log.stats = r.stats;
  } catch (const PlanarRunFailure& e) {
    fail(log, e);
    run.history = rod.take();  // up to the failure
  }
}

// The size of the position, rate and crank-speed groups of z (shooting's
// perturbations and its error measure).
struct Groups {
  int half;
  bool speed;
  double norm(const Eigen::VectorXd& z, int g) const {
    if (g == 2) return speed ? std::abs(z(2 * half)) : 0.0;
    return z.segment(g * half, half).cwiseAbs().maxCoeff();
  }
};

// One revolution from the section state z (theta = 0): P(z), the samples
// kept in rev.
bool propagate(const PlanarSliderCrank& m, const CorotationalRunOptions& o, RunLog& log, CorotationalRun& run,
               const Eigen::VectorXd& z, Revolution& rev, Eigen::VectorXd& zT) {
  if (!planar_revolution(m, o, log, m.state_at(0, z), rev)) return false;
  zT = m.independent_state(rev.end);
  ++run.revolutions;
  if (o.on_revolution)
    o.on_revolution(run.revolutions, std::min(o.max_periods, static_cast<int>(z.size()) + 2 + o.max_newton));
  if (run.revolutions >= o.max_periods) {
    return log.fail(Status::not_converged,
                    "shooting: " + std::to_string(run.revolutions) + " revolutions (the cap) before the tolerance",
                    rev.end.getTime());
  }
  return true;
}

// Under generalized-alpha the monodromy's revolutions iterate Newton to
// this fraction of its tolerance instead of taking the fixed iterations.
// A fixed-iteration step's result depends on the Newton matrix it used, and
// a perturbed revolution refreshes that matrix at other steps than the
// unperturbed one (a slow iteration is redone with a fresh matrix): a
// difference quotient then measures that unconverged error, not the map's
// derivative (on the seed's rod at 16 two-node elements a multiplier of 85
// against the 0.73 that revolutions observe; at 4 two-node elements
// Newton's corrections grew). Converged to 1e-3 of the tolerance the
// steps' error is far below the perturbations, which are then the first
// revolution's response as under CPodes (measured at 16 two-node elements
// with a hundredth of it: 1e-1 of the tolerance gives a multiplier of 0.60,
// 1e-2 0.726, 1e-3 0.722; docs/benchmarks.md, "Steady state needs a smooth
// step").
constexpr double kMonodromyNewtonFactor = 1e-3;

// o with the integration the monodromy's revolutions take.
CorotationalRunOptions monodromy_options(const CorotationalRunOptions& o) {
  CorotationalRunOptions mo = o;
  if (is_fixed_step(o.integration.method)) {
    mo.integration.iterations = 0;
    mo.integration.newton_tolerance *= kMonodromyNewtonFactor;
  }
  return mo;
}

// The monodromy by differences around z0 (b = P(z0), with the run's
// integration; the differences are taken with monodromy_options').
bool monodromy(const PlanarSliderCrank& m, const CorotationalRunOptions& o, RunLog& log, CorotationalRun& run,
               const Eigen::VectorXd& z0, const Eigen::VectorXd& b, const Groups& g, Eigen::MatrixXd& Psi) {
  const bool fixed = is_fixed_step(o.integration.method);
  const CorotationalRunOptions mo = monodromy_options(o);
  const Eigen::VectorXd response = b - z0;
  const double h[3] = {std::max(g.norm(response, 0), 1e-9 * m.nominal().L),
                       std::max(g.norm(response, 1), 1e-9 * m.nominal().L * m.nominal().Omega),
                       std::max(g.norm(response, 2), 1e-6 * m.nominal().Omega)};
  const int n = static_cast<int>(z0.size());
  Psi.resize(n, n);
  Revolution rev;
  Eigen::VectorXd base = b, zT;
  if (fixed && !propagate(m, mo, log, run, z0, rev, base)) return false;  // P(z0) of the converged steps
  for (int j = 0; j < n; ++j) {
    const double hj = h[std::min(j / g.half, 2)];
    Eigen::VectorXd z = z0;
    z(j) += hj;
    if (!propagate(m, mo, log, run, z, rev, zT)) return false;
    Psi.col(j) = (zT - base) / hj;
  }
  return true;
}

void by_shooting(const PlanarSliderCrank& m, const CorotationalRunOptions& o, RunLog& log, CorotationalRun& run) {
  run.multiplier_source = "monodromy";
  const Eigen::VectorXd z0 = m.independent_state(m.initial_state());
  const int n = static_cast<int>(z0.size());
  const Groups g{(n - (m.nominal().torque_driven ? 1 : 0)) / 2, m.nominal().torque_driven};
  Revolution rev;
  Eigen::VectorXd b, zT;
  Eigen::MatrixXd Psi;
  if (!propagate(m, o, log, run, z0, rev, b) || !monodromy(m, o, log, run, z0, b, g, Psi)) return;
  run.floquet_multiplier = Psi.eigenvalues().cwiseAbs().maxCoeff();
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Eigen::MatrixXd::Identity(n, n) - Psi);
  if (!(lu.rcond() > 1e-13)) {
    log.fail(Status::singular,
             "shooting: I - monodromy is singular (largest multiplier " + fmt(run.floquet_multiplier) + ", rcond " +
                 fmt(lu.rcond()) + "; --steady revolutions needs no monodromy)",
             rev.end.getTime());
    return;
  }
  Eigen::VectorXd z = z0 + lu.solve(b - z0);  // P(z) ~ b + Psi (z - z0) = z
  for (int it = 0;; ++it) {
    if (!propagate(m, o, log, run, z, rev, zT)) return;
    report(rev, run);
    const Eigen::VectorXd dz = lu.solve(zT - z);
    double err = 0;
    for (int k = 0; k < 3; ++k) {
      if (k < 2 || g.speed) err = std::max(err, g.norm(dz, k) / std::max(g.norm(zT, k), 1e-300));
    }
    const double previous = run.steady_error_estimate;
    run.steady_error_estimate = run.difference = err;
    run.newton_iterations = it + 1;
    if (!std::isfinite(err)) {
      log.fail(Status::non_finite, "shooting: NaN in the periodicity residual", rev.end.getTime());
      return;
    }
    if (err <= o.tolerance) return;
    // A correction that stops shrinking is at the error of a restarted
    // integration; from the best iterate on, revolutions (one continued
    // integration) take the rest, their estimate with the monodromy's mu.
    if (it + 1 >= o.max_newton || (it > 0 && err > 0.5 * previous)) {
      z += dz;
      run.polished = true;
      by_planar_periods(m, o, log, run, m.state_at(0, z), run.floquet_multiplier);
      return;
    }
    z += dz;
  }
}

}  // namespace

double revolution_difference(const std::vector<Sample>& a, const std::vector<Sample>& b, bool with_speed) {
  if (a.empty() || a.size() != b.size() || a.front().node_displacement.size() != b.front().node_displacement.size()) {
    throw std::invalid_argument("revolution_difference: expected two revolutions of the same samples");
  }
  return difference(coefficients(a, with_speed), coefficients(b, with_speed), with_speed);
}

const char* to_string(CorotationalIntegrator m) {
  switch (m) {
    case CorotationalIntegrator::generalized_alpha:
      return kGeneralizedAlpha;
    case CorotationalIntegrator::radau:
      return kRadau;
    case CorotationalIntegrator::cpodes:
      break;
  }
  return "cpodes";
}

bool is_fixed_step(CorotationalIntegrator m) {
  return m != CorotationalIntegrator::cpodes;
}

const char* to_string(CorotationalSteady m) {
  return m == CorotationalSteady::shooting ? "shooting" : "revolutions";
}

CorotationalRun run_corotational(const PlanarSliderCrank& m, const CorotationalRunOptions& o) {
  check(o);
  CorotationalRun run;
  run.method = o.steady;
  run.floquet_multiplier = NAN;
  run.steady_error_estimate = INFINITY;
  RunLog log;
  log.max_cpu_s = o.max_cpu_s;
  if (o.steady == CorotationalSteady::shooting) {
    by_shooting(m, o, log, run);
  } else {
    by_planar_periods(m, o, log, run, m.initial_state(), NAN);
  }
  log.copy_to(run);
  return run;
}

TransientRun run_transient(const PlanarSliderCrank& m, const SimTK::State& start, const TransientOptions& o) {
  if (!(o.t_end > start.getTime()) || !(o.dt > 0) || !(o.accuracy > 0) || !(o.max_cpu_s > 0)) {
    throw std::invalid_argument(
        "run_transient: expected t_end after the start, and positive dt, accuracy and CPU limit");
  }
  TransientRun run;
  RunLog log;
  log.max_cpu_s = o.max_cpu_s;
  by_planar_transient(m, start, o, log, run);
  log.copy_to(run);
  return run;
}

RevolutionSummary summarize_revolution(const std::vector<Sample>& samples) {
  if (samples.empty()) throw std::invalid_argument("summarize_revolution: no samples");
  RevolutionSummary r;
  r.speed_min = INFINITY;
  r.deflection_min = r.deflection_rigid_min = r.D_B_min = INFINITY;
  r.deflection_max = r.deflection_rigid_max = r.D_B_max = -INFINITY;
  for (const auto& x : samples) {
    r.deflection_min = std::min(r.deflection_min, x.midspan_deflection);
    r.deflection_max = std::max(r.deflection_max, x.midspan_deflection);
    r.deflection_rigid_min = std::min(r.deflection_rigid_min, x.midspan_deflection_rigid);
    r.deflection_rigid_max = std::max(r.deflection_rigid_max, x.midspan_deflection_rigid);
    r.D_B_min = std::min(r.D_B_min, x.D_B);
    r.D_B_max = std::max(r.D_B_max, x.D_B);
    r.speed_min = std::min(r.speed_min, x.omega);
    r.speed_max = std::max(r.speed_max, x.omega);
    r.torque_mean += x.crank_torque / samples.size();
    r.torque_peak = std::max(r.torque_peak, std::abs(x.crank_torque));
    r.reaction_A_max = std::max(r.reaction_A_max, x.reaction_A.norm());
    r.reaction_B_max = std::max(r.reaction_B_max, x.reaction_B.norm());
    r.guide_normal_max = std::max(r.guide_normal_max, std::abs(x.normal_force));
    for (const auto& e : x.resultants) {
      r.axial_max = std::max(r.axial_max, std::abs(e.N));
      r.shear_max = std::max(r.shear_max, std::abs(e.Q));
      r.moment_max = std::max({r.moment_max, std::abs(e.M_a), std::abs(e.M_b)});
    }
    r.peak_strain = std::max(r.peak_strain, x.peak_strain);
    if (x.peak_stress > r.peak_stress) {
      r.peak_stress = x.peak_stress;
      r.peak_stress_theta = x.theta;
      r.peak_stress_element = x.peak_element;
    }
  }
  return r;
}

}  // namespace flexcrank::simbody
