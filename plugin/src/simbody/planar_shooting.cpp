// A planar mechanism's periodic steady state by shooting
// (run_planar_steady with PlanarSteadyOptions::shooting, planar_mechanism.h):
// Newton on the periodicity of the state on the period's section, its
// Jacobian by differences at the start and Broyden-updated after every
// correction.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

#include "planar_period.h"
#include "run_support.h"

namespace flexcrank::simbody::internal {

using SimTK::State;

namespace {

// Below this reciprocal condition number I - dP/dx is singular.
constexpr double kSingular = 1e-13;
// The monodromy's perturbations, of the size: 1e-3 made the 2-element
// compressor's multiplier 12 (a stable orbit: the beams' stiff strains
// respond nonlinearly to it), 1e-6 0.69; 1e-9 is CPodes' noise (accuracy
// 1e-10) on the pendulum's.
constexpr double kPerturbation = 1e-6;
// Generalized-alpha's Newton tolerance in the monodromy's periods where
// smooth steps fail, as a fraction of the run's. Its error must stay far
// below the perturbations of kPerturbation: on the seed's slider-crank
// file with 2-node beams (damping 0, 2e-5; 50 samples) 1e-3 gave a
// multiplier of 0.679 at 16 elements and 0.736 at 8, 1e-5 0.730 and
// 0.7184 (smooth steps at 8: 0.7195).
constexpr double kConvergedFactor = 1e-5;

// x: the section state's coordinates and speeds but the driving joint's
// coordinate (and a speed drive's speed), as places in the state's q and
// u, with their weights and which are angles.
class Section {
 public:
  Section(const PlanarMechanism& m, const State& s0) : m_(m), start_(s0) {
    const CoordinateScales c = coordinate_scales(m, s0);
    const model::PlanarMechanismSpec& spec = m.spec();
    const int drive = m.drive_joint() >= 0 ? m.y_index(s0, static_cast<size_t>(m.drive_joint())) : -1;
    const bool prescribed = spec.driven && spec.drive.kind == model::PlanarDriveKind::speed;
    if (drive >= 0) drive_ = &m.body(spec.joints[static_cast<size_t>(m.drive_joint())].child);
    drive_index_ = drive;
    // qdot = u on every mobilizer of a planar mechanism: q i's rate is u i.
    for (int i = 0; i < s0.getNQ(); ++i) {
      if (i != drive) entries_.push_back({i, false, c.weight[static_cast<size_t>(i)], c.angle[static_cast<size_t>(i)]});
    }
    for (int i = 0; i < s0.getNU(); ++i) {
      if (!(prescribed && i == drive)) entries_.push_back({i, true, c.weight[static_cast<size_t>(i)], false});
    }
  }

  Eigen::Index size() const { return static_cast<Eigen::Index>(entries_.size()); }

  // Each entry's squared weight in the norm Broyden's updates minimise: a
  // coordinate over spec().size, a speed over size / period.
  Eigen::VectorXd metric(double period) const {
    Eigen::VectorXd d(size());
    for (Eigen::Index k = 0; k < size(); ++k) {
      const Entry& e = entries_[static_cast<size_t>(k)];
      d(k) = std::pow(e.weight * (e.speed ? period : 1.0) / m_.spec().size, 2);
    }
    return d;
  }

  Eigen::VectorXd x(const State& s) const {
    Eigen::VectorXd x(size());
    for (Eigen::Index k = 0; k < size(); ++k) {
      const Entry& e = entries_[static_cast<size_t>(k)];
      x(k) = e.speed ? s.getU()[e.index] : s.getQ()[e.index];
    }
    return x;
  }

  // The start with x's entries, projected onto the loops, through
  // Acceleration. The driving joint's coordinate stays on the section: it
  // is locked while the coordinates are projected (a lock sets its speed
  // to zero: restored after), then the speeds are.
  State state(const Eigen::VectorXd& x) const {
    State s = start_;
    for (Eigen::Index k = 0; k < size(); ++k) {
      const Entry& e = entries_[static_cast<size_t>(k)];
      (e.speed ? s.updU() : s.updQ())[e.index] = x(k);
    }
    const SimTK::MultibodySystem& sys = m_.system();
    const double tolerance = 1e-12 * m_.spec().size;
    const double speed = drive_ ? s.getU()[drive_index_] : 0.0;
    if (drive_) drive_->lock(s, SimTK::Motion::Position);
    sys.realize(s, SimTK::Stage::Instance);
    sys.projectQ(s, tolerance);
    if (drive_) {
      drive_->unlock(s);
      s.updU()[drive_index_] = speed;
    }
    sys.realize(s, SimTK::Stage::Instance);
    sys.prescribe(s);
    sys.projectU(s, tolerance);
    sys.realize(s, SimTK::Stage::Acceleration);
    return s;
  }

  // b - a, its angles modulo 2 pi.
  Eigen::VectorXd difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    Eigen::VectorXd d = b - a;
    for (Eigen::Index k = 0; k < size(); ++k) {
      if (entries_[static_cast<size_t>(k)].angle) d(k) = std::remainder(d(k), 2 * M_PI);
    }
    return d;
  }

  // The perturbation of each entry: kPerturbation of the size (or of size
  // / period, for a speed) over the entry's weight.
  Eigen::VectorXd perturbations(double period) const {
    Eigen::VectorXd h(size());
    for (Eigen::Index k = 0; k < size(); ++k) {
      const Entry& e = entries_[static_cast<size_t>(k)];
      h(k) = kPerturbation * m_.spec().size / (e.speed ? period : 1.0) / e.weight;
    }
    return h;
  }

 private:
  struct Entry {
    int index;  // in q or u
    bool speed;
    double weight;
    bool angle;
  };
  const PlanarMechanism& m_;
  State start_;
  std::vector<Entry> entries_;
  const SimTK::MobilizedBody* drive_ = nullptr;  // the driving joint's child body
  int drive_index_ = -1;                         // its q's and u's index
};

// The shooting's periods: P(x), their count against the cap, their
// integrators' work.
class PeriodMap {
 public:
  PeriodMap(const PlanarMechanism& m, const PlanarRunOptions& o, const PlanarSteadyOptions& so, const Section& x)
      : m_(m), o_(o), smooth_(o), converged_(o), so_(so), x_(x), cpu0_(cpu_seconds()) {
    smooth_.alpha.smooth = true;
    converged_.alpha.iterations = 0;
    converged_.alpha.newton_tolerance *= kConvergedFactor;
  }

  // One period from the section state s; x one period later into xT.
  PlanarRun from(const State& s, Eigen::VectorXd& xT) { return from(s, xT, o_); }

  // The same with the run options o.
  PlanarRun from(const State& s, Eigen::VectorXd& xT, const PlanarRunOptions& o) {
    if (periods_ >= so_.max_periods) {
      std::ostringstream os;
      os << "steady state not reached by shooting in " << periods_ << " periods (--max-periods)";
      throw PlanarRunFailure(PlanarRunFailure::Kind::not_converged, os.str(), s.getTime());
    }
    m_.system().realize(s, SimTK::Stage::Acceleration);  // a State's assignment drops its realization
    PlanarRun r = steady_period_from(m_, o, s, cpu0_);
    ++periods_;
    add_stats(stats_, r.stats);
    xT = x_.x(r.final_state);
    return r;
  }

  // The monodromy dP/dx by differences around x0, b = P(x0).
  // A fixed-step method's periods are smooth ones (AlphaStepping::smooth):
  // its Newton iteration's redo thresholds make the map only piecewise
  // smooth, and a perturbed period that crosses one jumps by as much as
  // the perturbation does; b is then that map's too. A smooth step is
  // never redone, and where Newton diverges without a redo (a smooth
  // period fails: beams of 16 elements, or few samples and so few
  // Jacobians) the monodromy is taken again with periods whose Newton
  // iterates to kConvergedFactor of its tolerance.
  Eigen::MatrixXd monodromy(const Eigen::VectorXd& x0, const Eigen::VectorXd& b, double period) {
    if (!is_fixed_step(o_.integrator)) return differences(x0, b, period, o_, false);
    try {
      return differences(x0, b, period, smooth_, true);
    } catch (const PlanarRunFailure& e) {
      using Kind = PlanarRunFailure::Kind;
      if (e.kind == Kind::not_converged || e.kind == Kind::cpu_limit) throw;  // a cap, not the steps
      ++converged_monodromies_;
      return differences(x0, b, period, converged_, true);
    }
  }

  // r, one of its periods, as the run's result: every period's count and
  // work, the CPU since the start.
  void finish(PlanarRun& r) const {
    r.steady.periods = periods_;
    r.steady.converged_monodromies = converged_monodromies_;
    r.steady.shooting = true;
    r.stats = stats_;
    r.cpu_s = cpu_seconds() - cpu0_;
  }

  int periods() const { return periods_; }

 private:
  // The differences with the run options o; rebase: b again with o.
  Eigen::MatrixXd differences(const Eigen::VectorXd& x0, Eigen::VectorXd b, double period, const PlanarRunOptions& o,
                              bool rebase) {
    if (rebase) from(x_.state(x0), b, o);
    const Eigen::VectorXd h = x_.perturbations(period);
    Eigen::MatrixXd psi(x0.size(), x0.size());
    Eigen::VectorXd xT;
    for (Eigen::Index j = 0; j < x0.size(); ++j) {
      Eigen::VectorXd x = x0;
      x(j) += h(j);
      from(x_.state(x), xT, o);
      psi.col(j) = x_.difference(b, xT) / h(j);
    }
    return psi;
  }

  const PlanarMechanism& m_;
  const PlanarRunOptions& o_;
  PlanarRunOptions smooth_;     // o_ with generalized-alpha's smooth steps
  PlanarRunOptions converged_;  // o_ with Newton iterated to kConvergedFactor of its tolerance
  const PlanarSteadyOptions& so_;
  const Section& x_;
  double cpu0_;
  int periods_ = 0, converged_monodromies_ = 0;
  IntegratorStats stats_;
};

double largest_multiplier(const Eigen::MatrixXd& psi) {
  return psi.size() == 0 ? 0.0 : psi.eigenvalues().cwiseAbs().maxCoeff();
}

// Periods from the last iterate s take the rest of the way (polished).
PlanarRun polish(const PlanarMechanism& m, const PlanarRunOptions& o, const PlanarSteadyOptions& so, const State& s,
                 PeriodMap& map, PlanarRun& last) {
  PlanarSteadyOptions p = so;
  p.shooting = false;
  p.max_periods = so.max_periods - map.periods();
  if (p.max_periods < 2) {
    std::ostringstream os;
    os << "steady state not reached by shooting in " << map.periods() << " periods (--max-periods): estimated error "
       << last.steady.error_estimate << " > tolerance " << so.tolerance;
    throw PlanarRunFailure(PlanarRunFailure::Kind::not_converged, os.str(), s.getTime());
  }
  PlanarRun r = run_planar_steady(m, o, p, s);
  const int periods = r.steady.periods;
  const IntegratorStats work = r.stats;
  map.finish(r);
  add_stats(r.stats, work);
  r.steady.periods += periods;
  r.steady.monodromy_multiplier = r.steady.multiplier;  // the periods' observed contraction
  r.steady.newton_iterations = last.steady.newton_iterations;
  r.steady.polished = true;
  r.assembly_residual = last.assembly_residual;
  return r;
}

}  // namespace

PlanarRun planar_shooting(const PlanarMechanism& m, const PlanarRunOptions& o, const PlanarSteadyOptions& so,
                          const State& s0) {
  const Section section(m, s0);
  PeriodMap map(m, o, so, section);
  Eigen::VectorXd x = section.x(s0), F, F_before, x_before;
  PlanarRun r = map.from(s0, F);
  F = section.difference(x, F);  // the residual P(x) - x
  const Eigen::MatrixXd psi = map.monodromy(x, x + F, r.steady.period);
  const double mu = largest_multiplier(psi);
  // A ~ I - dP/dx, Broyden-updated after every correction.
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(x.size(), x.size()) - psi;
  const Eigen::VectorXd metric = section.metric(r.steady.period);
  const double assembly = largest_loop_residual(m, s0);
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0;; ++it) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(A);
    if (x.size() > 0 && !(lu.rcond() > kSingular)) {
      std::ostringstream os;
      os << "shooting: I - monodromy is singular (largest multiplier " << mu << ", reciprocal condition " << lu.rcond()
         << "): a coordinate that nothing holds to a period";
      throw PlanarRunFailure(PlanarRunFailure::Kind::singular, os.str(), r.final_state.getTime());
    }
    const State s = section.state(x + lu.solve(F));  // P(x + dx) ~ P(x) + (I - A) dx = x + dx
    x_before = x;
    F_before = F;
    x = section.x(s);
    r = map.from(s, F);
    F = section.difference(x, F);
    const Eigen::VectorXd step = section.difference(x_before, x), w = metric.cwiseProduct(step);
    if (step.dot(w) > 0) A += (F_before - F - A * step) * w.transpose() / step.dot(w);
    // The estimate: the next correction's change of the channels.
    const Eigen::VectorXd dx = A.partialPivLu().solve(F);
    const double err = channel_change(m, state_sample(m, s), state_sample(m, section.state(x + dx)), r);
    r.steady.change = r.steady.error_estimate = err;
    r.steady.newton_iterations = it + 1;
    r.assembly_residual = assembly;
    if (!std::isfinite(err)) {
      std::ostringstream os;
      os << "shooting: NaN or Inf in the periodicity residual at t = " << r.final_state.getTime() << " s";
      throw PlanarRunFailure(PlanarRunFailure::Kind::non_finite, os.str(), r.final_state.getTime());
    }
    if (err <= so.tolerance) {
      // The steady state's own multiplier: its monodromy by differences.
      const Eigen::MatrixXd at = map.monodromy(x, x + F, r.steady.period);
      r.steady.multiplier = r.steady.monodromy_multiplier = largest_multiplier(at);
      map.finish(r);
      return r;
    }
    // A correction that stops shrinking is at the integrator's error;
    // periods from here take the rest.
    if (it + 1 >= so.max_newton || err > 0.5 * previous) return polish(m, o, so, s, map, r);
    previous = err;
  }
}

}  // namespace flexcrank::simbody::internal
