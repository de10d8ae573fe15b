// The runs of a planar mechanism (PlanarMechanism, planar_mechanism.h):
// the integration with its checks of every step, the samples, and the
// periodic steady state.
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "energy_balance.h"
#include "flexcrank/model/mechanism_spec.h"
#include "flexcrank/simbody/integrators.h"
#include "flexcrank/simbody/planar_mechanism.h"
#include "fourier_change.h"
#include "planar_period.h"
#include "run_support.h"
#include "steady_estimate.h"
#include "stepping.h"

namespace flexcrank::simbody {

using internal::cpu_seconds;
using model::InputError;
using model::PlanarJointKind;
using SimTK::State;

namespace {

// The free Jacobian's reciprocal condition number below this is a lost
// degree of freedom.
constexpr double kSingularDet = 1e-9;
// An integrator that fails after a step with a reciprocal condition number
// below this failed on the singular pose (it falls like the distance).
constexpr double kNearSingularDet = 1e-2;

// Watches every step for a lost degree of freedom: while the loops keep
// their rank, the free Jacobian's reciprocal condition number stays away
// from zero and the determinant of the Jacobian completed by an orthonormal
// basis of the free directions (carried along from the step before) keeps
// its sign.
class RankWatch {
 public:
  RankWatch(const PlanarMechanism& m, const State& s) : m_(m) {
    // Through a beam a loop keeps its rank: the beam's compliance carries
    // the rigid mechanism's toggle (its axial stiffness, its load).
    if (m.loops_through_beams()) return;
    const Eigen::MatrixXd g = m.free_jacobian(s);
    if (g.rows() == 0) return;
    active_ = true;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(g, Eigen::ComputeFullV);
    z_ = svd.matrixV().rightCols(g.cols() - g.rows());
    sign_ = det(g) > 0 ? 1 : -1;
  }

  // Throws when the step to s lost a degree of freedom.
  void check(const State& s) {
    if (!active_) return;
    const Eigen::MatrixXd g = m_.free_jacobian(s);
    const double d = det(g);
    last_ = std::abs(d);
    if (m_.drive_joint() >= 0) drive_q_ = m_.q(s, static_cast<size_t>(m_.drive_joint()));
    if (!(std::abs(d) > kSingularDet) || (d > 0 ? 1 : -1) != sign_) {
      fail(s.getTime(), std::abs(d) > kSingularDet ? " after a change of sign" : "");
    }
    // Carry the free directions along: project onto the new null space and
    // orthonormalise in order (small steps keep their orientation).
    const Eigen::MatrixXd p =
        Eigen::MatrixXd::Identity(g.cols(), g.cols()) - g.transpose() * (g * g.transpose()).ldlt().solve(g);
    Eigen::MatrixXd z = p * z_;
    for (Eigen::Index c = 0; c < z.cols(); ++c) {
      for (Eigen::Index k = 0; k < c; ++k) z.col(c) -= z.col(k).dot(z.col(c)) * z.col(k);
      z.col(c).normalize();
    }
    z_ = z;
  }

  // An integrator failure at t is a lost degree of freedom when the last
  // step came close to one (the step onto the singular pose is what
  // fails): throws that.
  void integrator_failed(double t) const {
    if (active_ && last_ < kNearSingularDet) fail(t, ", where the integrator failed");
  }

 private:
  [[noreturn]] void fail(double t, const char* how) const {
    std::ostringstream os;
    os << "loses a degree of freedom at t = " << t << " s";
    const model::PlanarMechanismSpec& spec = m_.spec();
    if (spec.driven) os << " (joint '" << spec.drive.joint << "' driven to " << drive_q_ << ")";
    os << ": the loops' Jacobian became singular (a change point or a toggle position driven through), "
          "reciprocal condition number "
       << last_ << how;
    throw PlanarRunFailure(PlanarRunFailure::Kind::lost_freedom, os.str(), t);
  }

  // The free Jacobian's reciprocal condition number, with the sign of the
  // determinant of [g; z^T] (the orientation of its rows).
  double det(const Eigen::MatrixXd& g) const {
    Eigen::MatrixXd a(g.cols(), g.cols());
    a.topRows(g.rows()) = g;
    a.bottomRows(z_.cols()) = z_.transpose();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(g);
    const Eigen::VectorXd& sv = svd.singularValues();
    const double rcond = sv(0) > 0 ? sv(sv.size() - 1) / sv(0) : 0;
    return a.determinant() < 0 ? -rcond : rcond;
  }

  const PlanarMechanism& m_;
  bool active_ = false;
  Eigen::MatrixXd z_;
  int sign_ = 1;
  double last_ = 1;     // the reciprocal condition number at the last step checked
  double drive_q_ = 0;  // the driving joint's coordinate there
};

// The energy balance (internal::EnergyBalance) over every internal step,
// PlanarRun's energy_balance_residual and gross_work: W is the ledger's
// drive + effort - damping - friction - structural (0 at the start).
class EnergyAccount {
 public:
  EnergyAccount(const PlanarMechanism& m, const State& s0)
      : m_(m), balance_(s0.getTime(), m.mechanical_energy(s0), work(s0), power(s0)) {}
  void add(const State& s) { balance_.add(s.getTime(), m_.mechanical_energy(s), work(s), power(s)); }
  double residual() const { return balance_.residual(); }
  double gross() const { return balance_.gross(); }
  // Starts the balance again from s.
  void restart(const State& s) { balance_ = {s.getTime(), m_.mechanical_energy(s), work(s), power(s)}; }

 private:
  double work(const State& s) const {
    const PlanarMechanism::Powers w = m_.work(s);
    return w.drive + w.effort - w.damping - w.friction - w.structural;
  }
  double power(const State& s) const {
    const PlanarMechanism::Powers p = m_.powers(s);
    return std::abs(p.drive) + std::abs(p.effort) + p.damping + p.friction + p.structural;
  }
  const PlanarMechanism& m_;
  internal::EnergyBalance balance_;
};

// The first crossing of each joint limit.
void check_limits(const PlanarMechanism& m, const State& s, double force, PlanarRun& r) {
  const model::PlanarMechanismSpec& spec = m.spec();
  auto cross = [&r, &s](const std::string& joint, const char* what, double value, double limit) {
    for (const LimitCrossing& c : r.crossings)
      if (c.joint == joint && c.what == what) return;
    r.crossings.push_back({joint, what, s.getTime(), value, limit});
  };
  for (size_t j = 0; j < spec.joints.size(); ++j) {
    const model::PlanarJoint& J = spec.joints[j];
    const double q = m.q(s, j), u = m.u(s, j);
    if (J.has_range && q < J.lower) cross(J.name, "range", q, J.lower);
    if (J.has_range && q > J.upper) cross(J.name, "range", q, J.upper);
    if (J.max_speed > 0 && std::abs(u) > J.max_speed) cross(J.name, "velocity", u, J.max_speed);
    // The actuator's effort: the drive's and the effort table's.
    const bool driving = static_cast<int>(j) == m.drive_joint();
    const bool tabled = std::any_of(spec.efforts.begin(), spec.efforts.end(),
                                    [&J](const model::PlanarEffortTable& t) { return t.joint == J.name; });
    const double effort = (driving ? force : 0.0) + m.joint_load(s, j).table;
    if (J.max_effort > 0 && (driving || tabled) && std::abs(effort) > J.max_effort) {
      cross(J.name, "effort", effort, J.max_effort);
    }
  }
}

// The beams' resultants at sample i, and their peaks so far.
void record_beams(const PlanarMechanism& m, const State& s, Eigen::Index i, PlanarRun& r) {
  for (size_t k = 0; k < m.beams().size(); ++k) {
    const CorotationalBeam& b = *m.beams()[k];
    const model::PlanarBeam& spec = m.spec().links[m.beam_links()[k]].beam;
    const std::vector<CorotationalBeam::Resultants> x = b.resultants(s);
    const PeakStress peak = peak_stress(model::make_section(spec), x);
    PlanarRun::BeamSamples& at = r.sections[k];
    for (size_t e = 0; e < x.size(); ++e) {
      const Eigen::Index c = static_cast<Eigen::Index>(e);
      at.N(i, c) = x[e].N;
      at.Q(i, c) = x[e].Q;
      at.M_a(i, c) = x[e].M_a;
      at.M_b(i, c) = x[e].M_b;
    }
    at.stress(i) = peak.stress;
    PlanarRun::BeamPeaks& p = r.beams[k];
    if (peak.stress > p.stress) {
      p.stress = peak.stress;
      p.t_stress = s.getTime();
      p.element = peak.element;
    }
    p.strain = std::max(p.strain, peak.strain);
    p.N = std::max(p.N, at.N.row(i).cwiseAbs().maxCoeff());
    p.Q = std::max(p.Q, at.Q.row(i).cwiseAbs().maxCoeff());
    p.M = std::max({p.M, at.M_a.row(i).cwiseAbs().maxCoeff(), at.M_b.row(i).cwiseAbs().maxCoeff()});
    r.deflection(i, static_cast<Eigen::Index>(k)) = b.deflection_from_chord(s, b.length() / 2);
    p.deflection = std::max(p.deflection, std::abs(r.deflection(i, static_cast<Eigen::Index>(k))));
  }
}

void record(const PlanarMechanism& m, const State& s, Eigen::Index i, PlanarRun& r) {
  r.t(i) = s.getTime();
  for (size_t j = 0; j < m.spec().joints.size(); ++j) {
    r.q(i, static_cast<Eigen::Index>(j)) = m.q(s, j);
    r.u(i, static_cast<Eigen::Index>(j)) = m.u(s, j);
  }
  r.drive_force(i) = m.drive_force(s);
  for (size_t j = 0; j < m.spec().joints.size(); ++j) {
    const SimTK::Vec2 R = m.joint_reaction(s, j);
    r.reaction_x(i, static_cast<Eigen::Index>(j)) = R[0];
    r.reaction_y(i, static_cast<Eigen::Index>(j)) = R[1];
  }
  for (size_t l = 0; l < m.spec().loops.size(); ++l) {
    const SimTK::Vec2 R = m.loop_reaction(s, l);
    r.loop_reaction_x(i, static_cast<Eigen::Index>(l)) = R[0];
    r.loop_reaction_y(i, static_cast<Eigen::Index>(l)) = R[1];
  }
  r.energy(i) = m.mechanical_energy(s);
  const PlanarMechanism::Powers w = m.work(s);
  r.ledger.row(i) << w.drive, w.effort, w.damping, w.friction, w.structural;
  record_beams(m, s, i, r);
  r.max_loop_residual = std::max(r.max_loop_residual, internal::largest_loop_residual(m, s));
  // A mechanism without loops has empty loop columns: no row of those (its
  // data is null, an offset on it undefined).
  auto finite = [i](const Eigen::MatrixXd& x) { return x.cols() == 0 || x.row(i).allFinite(); };
  if (!finite(r.q) || !finite(r.u) || !std::isfinite(r.drive_force(i)) || !std::isfinite(r.energy(i)) ||
      !finite(r.ledger) || !finite(r.reaction_x) || !finite(r.reaction_y) || !finite(r.loop_reaction_x) ||
      !finite(r.loop_reaction_y)) {
    std::ostringstream os;
    os << "NaN or Inf in the state at t = " << s.getTime() << " s";
    throw PlanarRunFailure(PlanarRunFailure::Kind::non_finite, os.str(), s.getTime());
  }
  check_limits(m, s, r.drive_force(i), r);
}

}  // namespace

namespace {

// Where the samples fall: equally in time from t0, or in the driving
// joint's angle from angle0 (a motor's turns, model::turn_periodic).
struct Clock {
  bool by_angle = false;
  size_t joint = 0;
  double start = 0, span = 0;  // [s] or [rad]
};

// The run's integration (internal::Stepping) with the checks of every
// internal step (the rank watch, the energy account), stopping at report
// times or at a joint's angles; its failures one line each.
class Integration {
 public:
  // c and samples: where the run's samples fall (generalized-alpha's steps
  // per sample interval).
  Integration(const PlanarMechanism& m, const PlanarRunOptions& o, const State& s0, double cpu0, const Clock& c,
              int samples)
      : m_(m),
        cpu0_(cpu0),
        measure_(o.measure),
        capture_(o.capture_warnings ? std::make_unique<StderrCapture>() : nullptr),
        watch_(m, s0),
        energy_(m, s0),
        stepping_(m.system(), setup(o, s0, c, samples), s0) {}

  // PlanarRunOptions::measure at sample i of n into r.measured (sized at
  // the first); nothing without a measure.
  void measure(const State& s, Eigen::Index i, Eigen::Index n, PlanarRun& r) const {
    if (!measure_) return;
    const Eigen::VectorXd v = measure_(s);
    if (i == 0) r.measured.resize(n, v.size());
    if (v.size() != r.measured.cols()) {
      std::ostringstream os;
      os << "run_planar_mechanism: the run's measure gave " << v.size() << " values at t = " << s.getTime() << " s, "
         << r.measured.cols() << " at the period's start";
      throw std::invalid_argument(os.str());
    }
    if (!v.allFinite()) {
      std::ostringstream os;
      os << "NaN or Inf in the run's measure at t = " << s.getTime() << " s";
      throw PlanarRunFailure(PlanarRunFailure::Kind::non_finite, os.str(), s.getTime());
    }
    r.measured.row(i) = v.transpose();
  }

  // The last target reached, through Acceleration.
  const State& state() const { return stepping_.state(); }

  // Integrates to the report time `target`; the state there.
  const State& to(double target) {
    guarded([&] { stepping_.to_time(target); });
    return state();
  }

  // Integrates until tree joint j's coordinate reaches `target` from below
  // (internal::Stepping::to_angle); the state there.
  const State& to_angle(size_t j, double target) {
    guarded([&] { stepping_.to_angle(m_.body(m_.spec().joints[j].child), m_.spec().joints[j].name, target); });
    return state();
  }

  // The energy balance from the present state on (a steady run's last
  // period's).
  void restart_energy() { energy_.restart(state()); }

  // The run's totals into r.
  void finish(PlanarRun& r) const {
    r.final_state = state();
    m_.system().realize(r.final_state, SimTK::Stage::Acceleration);
    r.energy_balance_residual = energy_.residual();
    r.gross_work = energy_.gross();
    stepping_.add_stats_to(r.stats);
    if (capture_) {
      r.stats.warnings = capture_->lines();
      r.stats.first_warning = capture_->first_line();
    }
    r.cpu_s = cpu_seconds() - cpu0_;
  }

 private:
  // The integrator (PlanarRunOptions::integrator): generalized-alpha's
  // steps and Jacobians per sample interval (PlanarRunOptions::alpha); every
  // internal step checked.
  internal::SteppingSetup setup(const PlanarRunOptions& o, const State& s0, const Clock& c, int samples) {
    internal::SteppingSetup su;
    su.integrator = planar_integrator(m_, o);
    su.accuracy = o.accuracy;
    su.every_step = o.every_step;
    su.cpu0 = cpu0_;
    su.max_cpu_s = o.max_cpu_s;
    su.capture = capture_.get();
    su.on_step = [this](const State& s) {
      watch_.check(s);
      energy_.add(s);
    };
    if (!is_fixed_step(su.integrator)) return su;
    const double period = alpha_period(c, s0);
    // The clock's span in time (a motor's turns at the period's speed).
    const double span = c.by_angle ? c.span / (2 * M_PI) * period : c.span;
    su.alpha = alpha_plan(o.alpha, m_.spec().size, period, span / samples);
    su.alpha.options.weights = internal::coordinate_scales(m_, s0).weight;
    su.alpha.options.blocks = o.alpha_blocks;
    su.alpha.options.bandwidth = o.alpha_bandwidth;
    su.alpha_steps_per_sample = whole_steps(span / samples, su.alpha.h_max);
    return su;
  }

  // generalized-alpha's period (PlanarRunOptions::alpha).
  double alpha_period(const Clock& c, const State& s0) const {
    const model::PlanarMechanismSpec& spec = m_.spec();
    const int d = m_.drive_joint();
    if (d >= 0 && spec.drive.kind == model::PlanarDriveKind::motor &&
        spec.joints[static_cast<size_t>(d)].kind == PlanarJointKind::pin) {
      const double w = std::abs(m_.u(s0, static_cast<size_t>(d)));
      return 2 * M_PI / (w > 0 ? w : spec.drive.free_speed);
    }
    std::string why;
    const double T = model::time_period(spec, why);
    return T > 0 ? T : c.span;
  }

  // Runs f; a failure becomes one line (an integrator's failure near a
  // singular pose: the lost degree of freedom).
  template <class F>
  void guarded(F f) {
    try {
      f();
    } catch (const internal::StepFailure& e) {
      if (e.kind == internal::StepFailureKind::integrator_failed) watch_.integrator_failed(e.t);
      throw PlanarRunFailure(internal::failure_kind(e.kind), e.what(), e.t);
    }
  }

  const PlanarMechanism& m_;
  double cpu0_;
  std::function<Eigen::VectorXd(const State&)> measure_;
  std::unique_ptr<StderrCapture> capture_;  // PlanarRunOptions::capture_warnings
  RankWatch watch_;
  EnergyAccount energy_;
  internal::Stepping stepping_;  // after the checks its on_step calls
};

// Sizes r's per-sample outputs for n samples. The beams' peaks start again.
void size_samples(const PlanarMechanism& m, Eigen::Index n, PlanarRun& r) {
  const Eigen::Index nj = static_cast<Eigen::Index>(m.spec().joints.size());
  r.t.resize(n);
  r.q.resize(n, nj);
  r.u.resize(n, nj);
  r.drive_force.resize(n);
  r.reaction_x.resize(n, nj);
  r.reaction_y.resize(n, nj);
  r.energy.resize(n);
  r.ledger.resize(n, 5);
  r.loop_reaction_x.resize(n, static_cast<Eigen::Index>(m.spec().loops.size()));
  r.loop_reaction_y.resize(n, static_cast<Eigen::Index>(m.spec().loops.size()));
  r.deflection.resize(n, static_cast<Eigen::Index>(m.beams().size()));
  r.beams.assign(m.beams().size(), PlanarRun::BeamPeaks());
  r.sections.assign(m.beams().size(), PlanarRun::BeamSamples());
  for (size_t k = 0; k < m.beams().size(); ++k) {
    const Eigen::Index subs = m.beams()[k]->nodes() - 1;  // a sub-element between each two nodes
    for (Eigen::MatrixXd* x : {&r.sections[k].N, &r.sections[k].Q, &r.sections[k].M_a, &r.sections[k].M_b})
      x->resize(n, subs);
    r.sections[k].stress.resize(n);
  }
}

// Samples the clock's span into r: samples + 1 rows, the first the
// integration's present state. The beams' peaks start again; crossings and
// the largest loop residual carry on.
void sample(const PlanarMechanism& m, Integration& in, const Clock& c, int samples, PlanarRun& r) {
  const Eigen::Index n = samples + 1;
  size_samples(m, n, r);
  record(m, in.state(), 0, r);
  in.measure(in.state(), 0, n, r);
  for (Eigen::Index i = 1; i < n; ++i) {
    const double at = c.start + c.span * static_cast<double>(i) / static_cast<double>(samples);
    const State& s = c.by_angle ? in.to_angle(c.joint, at) : in.to(at);
    record(m, s, i, r);
    in.measure(s, i, n, r);
  }
}

void check_options(const PlanarRunOptions& o) {
  if (o.samples < 1 || !(o.accuracy > 0) || !(o.max_cpu_s > 0)) {
    throw std::invalid_argument("run_planar_mechanism: samples, accuracy and max_cpu_s must be positive");
  }
  if (!o.integrator.empty() && !is_fixed_step(o.integrator) && !is_integrator(o.integrator)) {
    throw std::invalid_argument("run_planar_mechanism: no integrator '" + o.integrator + "'");
  }
}

}  // namespace

namespace {

// A motor's turns from its joint's angle `from`, or refuses a mechanism
// that has none.
Clock turns_of_the_motor(const PlanarMechanism& m, double turns, double from) {
  std::string why;
  if (!model::turn_periodic(m.spec(), why)) {
    throw InputError(m.spec().source + ": no turns to run by: " + why);
  }
  const size_t j = static_cast<size_t>(m.drive_joint());
  return {true, j, from, 2 * M_PI * turns};
}

// The drive's angle in s (0 without a drive).
double drive_angle(const PlanarMechanism& m, const State& s) {
  return m.drive_joint() < 0 ? 0.0 : m.q(s, static_cast<size_t>(m.drive_joint()));
}

}  // namespace

bool is_fixed_step(const std::string& integrator) {
  return integrator == kGeneralizedAlpha || integrator == kRadau;
}

std::string planar_integrator(const PlanarMechanism& m, const PlanarRunOptions& o) {
  return !o.integrator.empty() ? o.integrator : m.beams().empty() ? "rk-merson" : "cpodes";
}

PlanarRun run_planar_mechanism(const PlanarMechanism& m, const PlanarRunOptions& o) {
  return run_planar_mechanism(m, o, m.assembled_state());
}

PlanarRun run_planar_mechanism(const PlanarMechanism& m, const PlanarRunOptions& o, const State& start) {
  check_options(o);
  m.system().realize(start, SimTK::Stage::Acceleration);  // a copied State may have dropped its realization
  const double t0 = start.getTime();
  if (o.turns < 0 || (o.turns == 0 && !(o.t_end > t0))) {
    throw std::invalid_argument("run_planar_mechanism: expected turns, or a t_end after the start's time");
  }
  const Clock c =
      o.turns > 0 ? turns_of_the_motor(m, o.turns, drive_angle(m, start)) : Clock{false, 0, t0, o.t_end - t0};
  const double cpu0 = cpu_seconds();
  Integration in(m, o, start, cpu0, c, o.samples);
  PlanarRun r;
  r.assembly_residual = internal::largest_loop_residual(m, start);
  sample(m, in, c, o.samples, r);
  in.finish(r);
  return r;
}

namespace {

// The period of a mechanism periodic in time, or a turn of its motor's
// joint (model::turn_periodic; T is then 2 pi), from the start s; refuses
// one that is neither.
Clock steady_period(const PlanarMechanism& m, const State& s) {
  const model::PlanarMechanismSpec& spec = m.spec();
  std::string why;
  if (model::turn_periodic(spec, why)) return turns_of_the_motor(m, 1, drive_angle(m, s));
  if (spec.driven && spec.drive.kind == model::PlanarDriveKind::motor) {
    throw InputError(spec.source + ": no periodic steady state: " + why);
  }
  const double T = model::time_period(spec, why);
  if (T == 0) throw InputError(spec.source + ": no periodic steady state: " + why);
  for (const model::PlanarEffortTable& t : spec.efforts) {
    if (t.by == model::EffortIndex::time && std::abs(t.period - T) > 1e-12 * T) {
      throw InputError(spec.source + ": no periodic steady state: the effort table by time on joint '" + t.joint +
                       "' has period " + model::format_number(t.period) + " s, the drive's turn " +
                       model::format_number(T) + " s");
    }
  }
  return {false, 0, s.getTime(), T};
}

// One channel's change between two periods relative to its swing (its
// largest distance from its mean over `swing`, at least `floor`).
double relative_change(const Eigen::VectorXd& before, const Eigen::VectorXd& now, const Eigen::VectorXd& swing,
                       bool angle, double floor) {
  Eigen::VectorXd d = now - before;
  if (angle)
    for (Eigen::Index i = 0; i < d.size(); ++i) d(i) = std::remainder(d(i), 2 * M_PI);
  const double most = (swing.array() - swing.mean()).abs().maxCoeff();
  return d.cwiseAbs().maxCoeff() / std::max(most, floor);
}

// A period's change from the one before (run_planar_steady): the channels',
// or so.by_measure the measure's Fourier coefficients over the period's
// samples but its end.
double period_change(const PlanarMechanism& m, const PlanarSteadyOptions& so, const PlanarRun& before,
                     const PlanarRun& now) {
  if (!so.by_measure) return internal::channel_change(m, before, now, now);
  if (so.measure_speeds > now.measured.cols()) {
    throw std::invalid_argument("run_planar_steady: measure_speeds " + std::to_string(so.measure_speeds) +
                                " exceeds the measure's " + std::to_string(now.measured.cols()) + " values");
  }
  const Eigen::Index S = now.measured.rows() - 1;
  return internal::coefficient_change(internal::period_coefficients(now.measured.topRows(S)),
                                      internal::period_coefficients(before.measured.topRows(S)), so.measure_speeds);
}

}  // namespace

namespace internal {

CoordinateScales coordinate_scales(const PlanarMechanism& m, const State& s) {
  CoordinateScales c{std::vector<double>(static_cast<size_t>(s.getNQ()), 1.0),
                     std::vector<bool>(static_cast<size_t>(s.getNQ()), false)};
  for (size_t j = 0; j < m.spec().joints.size(); ++j) {
    if (m.spec().joints[j].kind != PlanarJointKind::pin) continue;
    const size_t i = static_cast<size_t>(m.y_index(s, j));
    c.weight[i] = m.spec().size;
    c.angle[i] = true;
  }
  const int q0 = s.getQStart(m.matter().getMySubsystemIndex());
  for (const std::unique_ptr<CorotationalBeam>& b : m.beams()) {
    for (int n = 0; n < b->nodes(); ++n) {
      const size_t i = static_cast<size_t>(q0 + b->node(n).getFirstQIndex(s));
      c.weight[i] = b->layout().sub_length;
      c.angle[i] = true;
    }
  }
  return c;
}

double channel_change(const PlanarMechanism& m, const PlanarRun& before, const PlanarRun& now,
                      const PlanarRun& swings) {
  const model::PlanarMechanismSpec& spec = m.spec();
  const double period = swings.t(swings.t.size() - 1) - swings.t(0);
  double change = 0;
  for (size_t j = 0; j < spec.joints.size(); ++j) {
    const model::PlanarJoint& J = spec.joints[j];
    const bool prescribed = static_cast<int>(j) == m.drive_joint() && spec.drive.kind == model::PlanarDriveKind::speed;
    if (J.kind == PlanarJointKind::weld || prescribed) continue;
    const bool pin = J.kind == PlanarJointKind::pin;
    // Floors far below any motion: 1e-9 of a half turn or of the size.
    const double q_floor = 1e-9 * (pin ? M_PI : spec.size), u_floor = q_floor / period;
    const Eigen::Index c = static_cast<Eigen::Index>(j);
    change = std::max(change, relative_change(before.q.col(c), now.q.col(c), swings.q.col(c), pin, q_floor));
    change = std::max(change, relative_change(before.u.col(c), now.u.col(c), swings.u.col(c), false, u_floor));
  }
  for (Eigen::Index b = 0; b < now.deflection.cols(); ++b) {
    change = std::max(change, relative_change(before.deflection.col(b), now.deflection.col(b), swings.deflection.col(b),
                                              false, 1e-12 * spec.size));
  }
  return change;
}

double largest_loop_residual(const PlanarMechanism& m, const State& s) {
  double most = 0;
  for (double e : m.loop_residuals(s)) most = std::max(most, e);
  return most;
}

PlanarRun state_sample(const PlanarMechanism& m, const State& s) {
  m.system().realize(s, SimTK::Stage::Acceleration);
  PlanarRun r;
  size_samples(m, 1, r);
  record(m, s, 0, r);
  return r;
}

PlanarRun steady_period_from(const PlanarMechanism& m, const PlanarRunOptions& o, const State& s, double cpu0) {
  const Clock c = steady_period(m, s);
  Integration in(m, o, s, cpu0, c, o.samples);
  PlanarRun r;
  r.steady.by_angle = c.by_angle;
  sample(m, in, c, o.samples, r);
  r.steady.period = r.t(r.t.size() - 1) - r.t(0);
  in.finish(r);
  return r;
}

}  // namespace internal

PlanarRun run_planar_steady(const PlanarMechanism& m, const PlanarRunOptions& o, const PlanarSteadyOptions& so) {
  return run_planar_steady(m, o, so, m.assembled_state());
}

PlanarRun run_planar_steady(const PlanarMechanism& m, const PlanarRunOptions& o, const PlanarSteadyOptions& so,
                            const State& s0) {
  check_options(o);
  m.system().realize(s0, SimTK::Stage::Acceleration);  // a copied State may have dropped its realization
  if (!(so.tolerance > 0) || so.max_periods < 2) {
    throw std::invalid_argument("run_planar_steady: expected a positive tolerance and max_periods >= 2");
  }
  if (so.by_measure && (!o.measure || so.measure_speeds < 0)) {
    throw std::invalid_argument("run_planar_steady: by_measure needs a measure and measure_speeds >= 0");
  }
  if (so.periods < 0 || (so.periods > 0 && so.shooting)) {
    throw std::invalid_argument("run_planar_steady: expected periods >= 0, and 0 with shooting");
  }
  if (so.shooting) {
    PlanarRun r = internal::planar_shooting(m, o, so, s0);
    m.system().realize(r.final_state, SimTK::Stage::Acceleration);  // assigned from a period's, unrealized
    return r;
  }
  const Clock c = steady_period(m, s0);
  const double cpu0 = cpu_seconds();
  Integration in(m, o, s0, cpu0, c, o.samples);
  PlanarRun r, before;
  r.assembly_residual = internal::largest_loop_residual(m, s0);
  r.steady.by_angle = c.by_angle;
  internal::PeriodChanges d(so.known_multiplier);
  r.steady.change = NAN;  // until a second period
  r.steady.error_estimate = INFINITY;
  const int most = so.periods > 0 ? so.periods : so.max_periods;
  for (int k = 0; k < most; ++k) {
    in.restart_energy();  // the balance over the period (the last one's reported)
    sample(m, in, {c.by_angle, c.joint, c.start + k * c.span, c.span}, o.samples, r);
    r.steady.periods = k + 1;
    r.steady.period = r.t(r.t.size() - 1) - r.t(0);
    if (k > 0) {
      d.add(period_change(m, so, before, r));
      PlanarRun::Steady& st = r.steady;
      st.change = d.change();
      st.multiplier = d.size() >= 2 || std::isfinite(so.known_multiplier) ? d.multiplier() : 0.0;
      // A change at the integrator's accuracy, or a mechanism without
      // degrees of freedom: the change is the distance.
      const bool floor = m.degrees_of_freedom() == 0 || st.change <= 100 * o.accuracy;
      st.error_estimate = floor ? st.change : d.estimate();
    }
    if (so.on_period) so.on_period(k + 1, most);
    if (so.periods == 0 && k > 0 && (r.steady.error_estimate <= so.tolerance || d.stalled())) break;
    before.q = r.q;
    before.u = r.u;
    before.deflection = r.deflection;
    before.measured = r.measured;
  }
  in.finish(r);
  if (so.periods == 0 && !(r.steady.error_estimate <= so.tolerance)) {
    std::ostringstream os;
    os << "steady state not reached in " << r.steady.periods << " " << so.period_noun << " (estimated error ";
    if (std::isfinite(r.steady.error_estimate)) {
      os << r.steady.error_estimate << " > tolerance " << so.tolerance;
    } else {
      os << "unknown: it needs two changes";  // one change gives no contraction
    }
    os << ", change " << r.steady.change << " per period";
    if (d.size() >= 2) os << ", contraction " << r.steady.multiplier;
    os << (d.stalled() ? std::string("; the change stopped falling, at the integrator's error: ") +
                             (is_fixed_step(o.integrator) ? "more --steps)" : "lower --accuracy)")
                       : ")");
    throw PlanarRunFailure(PlanarRunFailure::Kind::not_converged, os.str(), r.final_state.getTime());
  }
  return r;
}

}  // namespace flexcrank::simbody
