#include "flexcrank/simbody/generalized_alpha.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "run_support.h"

namespace flexcrank::simbody {

namespace {

using internal::finite;

// With fixed iterations, how far above the tolerance the estimated error
// after the last iteration may be before the step is redone.
constexpr double kFixedSlack = 100;

// Finite-difference step for a coordinate or speed of size v.
double difference_step(double v) {
  return 1e-7 * (1 + std::abs(v));
}

}  // namespace

bool same_step(double a, double b) {
  return std::abs(a - b) <= 1e-12 * std::abs(b);
}

int whole_steps(double span, double h_max) {
  return std::max(1, static_cast<int>(std::ceil(span / h_max - 1e-6)));
}

void add_stats(IntegratorStats& st, const GeneralizedAlpha::Stats& a) {
  st.steps += a.steps;
  st.attempts += a.steps + a.halvings;
  st.realizations += a.realizations;
  st.projections += a.projections;
  st.iterations += a.iterations;
  st.jacobians = std::max(st.jacobians, 0L) + a.jacobians;
  st.factorizations = std::max(st.factorizations, 0L) + a.factorizations;
  st.halvings = std::max(st.halvings, 0L) + a.halvings;
}

AlphaPlan alpha_plan(const AlphaStepping& a, double length, double period, double interval) {
  if (a.steps_per_period < 1 || !(length > 0) || !(period > 0) || !(interval > 0) || a.jacobians_per_period < 0) {
    throw std::invalid_argument("alpha_plan: expected steps, a length, a period and an interval all positive");
  }
  AlphaPlan plan;
  GeneralizedAlphaOptions& go = plan.options;
  go.rho_infinity = a.rho_infinity;
  go.position_tolerance = a.newton_tolerance * length;
  go.constraint_tolerance = std::max(kConstraintToleranceFactor * a.newton_tolerance, 1e-12) * length;
  go.fixed_iterations = a.iterations;
  go.smooth = a.smooth && a.iterations > 0;
  // Whole steps per sample interval (the ratio's rounding error spared).
  const int per_sample = std::max(1, static_cast<int>(std::ceil(a.steps_per_period * interval / period * (1 - 1e-12))));
  plan.h_max = interval / per_sample;
  if (a.jacobians_per_period > 0) {
    const int samples = std::max(1, static_cast<int>(std::lround(period / interval)));
    const double want = static_cast<double>(samples) / a.jacobians_per_period;
    int d = 1;
    for (int k = 1; k <= samples; ++k) {
      if (samples % k == 0 && std::abs(k - want) < std::abs(d - want)) d = k;
    }
    go.jacobian_interval = d * per_sample;
  }
  // Smooth steps are never redone, so their Jacobian must stay good
  // without the refreshes of slow iterations: one every sample interval
  // (8 a period failed a step on the bundled compressor).
  if (go.smooth) go.jacobian_interval = per_sample;
  return plan;
}

GeneralizedAlpha::GeneralizedAlpha(const SimTK::MultibodySystem& system, const GeneralizedAlphaOptions& options)
    : system_(system), o_(options) {
  const double rho = o_.rho_infinity;
  if (!(rho >= 0 && rho <= 1) || !(o_.position_tolerance > 0) || !(o_.max_contraction > 0 && o_.max_contraction < 1) ||
      o_.max_iterations < 1 || o_.max_halvings < 0 || o_.fixed_iterations < 0 || o_.jacobian_interval < 0 ||
      !(o_.constraint_tolerance > 0)) {
    throw std::invalid_argument(
        "GeneralizedAlpha: expected rho_infinity in [0, 1], positive tolerances, a contraction in (0, 1), at least "
        "one iteration and no negative halvings");
  }
  c_.alpha_m = (2 * rho - 1) / (rho + 1);
  c_.alpha_f = rho / (rho + 1);
  c_.gamma = 0.5 + c_.alpha_f - c_.alpha_m;
  c_.beta = 0.25 * (c_.gamma + 0.5) * (c_.gamma + 0.5);
}

void GeneralizedAlpha::initialize(const SimTK::State& start) {
  s_ = start;
  system_.realize(s_, SimTK::Stage::Instance);
  const int nu = s_.getNU();
  if (s_.getNQ() != nu) {
    throw std::invalid_argument("GeneralizedAlpha: needs qdot = u, but the system has " + std::to_string(s_.getNQ()) +
                                " q and " + std::to_string(nu) + " u");
  }
  system_.prescribe(s_);
  system_.project(s_, o_.constraint_tolerance);
  SimTK::Vector e(nu, 0.0), qdot;
  for (int i = 0; i < nu; ++i) {
    e[i] = 1;
    system_.getMatterSubsystem().multiplyByN(s_, false, e, qdot);
    for (int k = 0; k < nu; ++k) {
      if (qdot[k] != e[k]) {
        throw std::invalid_argument("GeneralizedAlpha: needs qdot = u, but speed " + std::to_string(i) +
                                    " is not the rate of coordinate " + std::to_string(i));
      }
    }
    e[i] = 0;
  }
  SimTK::Array_<SimTK::SystemUIndex> free;
  system_.getFreeUIndex(s_, free);
  free_.resize(static_cast<int>(free.size()));
  if (!o_.weights.empty() && static_cast<int>(o_.weights.size()) != nu) {
    throw std::invalid_argument("GeneralizedAlpha: expected " + std::to_string(nu) + " weights, got " +
                                std::to_string(o_.weights.size()));
  }
  is_free_.assign(nu, false);
  weight_.assign(free_.size(), 1.0);
  for (int k = 0; k < free_.size(); ++k) {
    free_[k] = free[k];
    is_free_[free[k]] = true;
    if (!o_.weights.empty()) weight_[k] = o_.weights[free[k]];
  }
  make_groups(nu);
  constrained_ = s_.getNQErr() + s_.getNUErr() > 0;
  pending_ = false;
  system_.realize(s_, SimTK::Stage::Acceleration);
  t0_ = s_.getTime();
  q0_ = s_.getQ();
  u0_ = s_.getU();
  z0_ = s_.getZ();
  ud0_ = s_.getUDot();
  zd0_ = s_.getZDot();
  a0_ = ud0_;
  h_previous_ = 0;
  index_ = 0;
  realized_ = true;
  have_jacobian_ = jacobian_fresh_ = false;
  factored_h_ = 0;
  message_.clear();
}

void GeneralizedAlpha::make_groups(int nu) {
  const int nf = static_cast<int>(free_.size());
  groups_.clear();
  if (o_.blocks.empty()) {
    for (int j = 0; j < nf; ++j) groups_.push_back({j});
    return;
  }
  if (static_cast<int>(o_.blocks.size()) != nu || o_.bandwidth < 0) {
    throw std::invalid_argument("GeneralizedAlpha: expected a block per coordinate (" + std::to_string(nu) +
                                ") and a bandwidth >= 0");
  }
  // Columns of blocks 2 bandwidth + 1 apart reach disjoint rows: colour a
  // column by its block modulo that and its place among its block's.
  const int period = 2 * o_.bandwidth + 1;
  std::map<int, int> seen;                    // block -> free columns so far
  std::map<std::pair<int, int>, int> colour;  // (block mod period, place) -> group
  for (int j = 0; j < nf; ++j) {
    const int b = o_.blocks[free_[j]];
    const std::pair<int, int> key{((b % period) + period) % period, seen[b]++};
    auto it = colour.find(key);
    if (it == colour.end()) {
      it = colour.emplace(key, static_cast<int>(groups_.size())).first;
      groups_.emplace_back();
    }
    groups_[it->second].push_back(j);
  }
}

bool GeneralizedAlpha::reaches(int j, int k) const {
  if (o_.blocks.empty()) return true;
  return std::abs(o_.blocks[free_[j]] - o_.blocks[free_[k]]) <= o_.bandwidth;
}

double GeneralizedAlpha::udot_free(int k) const {
  return s_.getUDot()[free_[k]];
}

void GeneralizedAlpha::place(double h) {
  const double am = c_.alpha_m, af = c_.alpha_f, b = c_.beta, g = c_.gamma;
  const int nu = q0_.size();
  SimTK::Vector& q = s_.updQ();
  SimTK::Vector& u = s_.updU();
  for (int i = 0; i < nu; ++i) {
    const double a1 = ((1 - af) * xall_[i] + af * ud0_[i] - am * a0_[i]) / (1 - am);
    q[i] = q0_[i] + h * u0_[i] + h * h * ((0.5 - b) * a0_[i] + b * a1);
    u[i] = u0_[i] + h * ((1 - g) * a0_[i] + g * a1);
  }
  s_.updTime() = t0_ + h;
  system_.prescribe(s_);
}

void GeneralizedAlpha::set_iterate(double h) {
  place(h);
  system_.realize(s_, SimTK::Stage::Acceleration);
  ++stats_.realizations;
  realized_ = false;
}

void GeneralizedAlpha::predict(double h) {
  xall_ = ud0_;
  if (h_previous_ > 0) {
    const double ratio = h / h_previous_;
    for (int i = 0; i < xall_.size(); ++i) xall_[i] += ratio * (ud0_[i] - ud_previous_[i]);
  }
}

void GeneralizedAlpha::refresh_jacobian(double h) {
  const int nf = static_cast<int>(free_.size());
  Jq_.resize(nf, nf);
  Ju_.resize(nf, nf);
  // At the step's predicted end: the chords there are turned by the
  // predictor's error only, not by a whole step (in Ground, the stiff
  // directions turn with them).
  predict(h);
  place(h);
  const SimTK::Vector q = s_.getQ(), u = s_.getU();
  system_.realize(s_, SimTK::Stage::Acceleration);
  Eigen::VectorXd base(nf);
  for (int k = 0; k < nf; ++k) base[k] = udot_free(k);
  // Every group's columns perturbed together (one realization per group
  // and kind), each column read from the rows its block reaches.
  for (const std::vector<int>& group : groups_) {
    for (int which = 0; which < 2; ++which) {
      SimTK::Vector& y = which == 0 ? s_.updQ() : s_.updU();
      const SimTK::Vector& y0 = which == 0 ? q : u;
      for (int j : group) y[free_[j]] += difference_step(y0[free_[j]]);
      system_.realize(s_, SimTK::Stage::Acceleration);
      Eigen::MatrixXd& J = which == 0 ? Jq_ : Ju_;
      for (int j : group) {
        const double d = difference_step(y0[free_[j]]);
        for (int k = 0; k < nf; ++k) J(k, j) = reaches(j, k) ? (udot_free(k) - base[k]) / d : 0.0;
      }
      SimTK::Vector& back = which == 0 ? s_.updQ() : s_.updU();
      for (int j : group) back[free_[j]] = y0[free_[j]];
    }
  }
  stats_.realizations += 2 * static_cast<long>(groups_.size()) + 1;
  ++stats_.jacobians;
  have_jacobian_ = jacobian_fresh_ = true;
  jacobian_h_ = h;
  factored_h_ = 0;
  realized_ = false;
}

void GeneralizedAlpha::factor(double h) {
  const double scale = (1 - c_.alpha_f) / (1 - c_.alpha_m);
  const double bq = c_.beta * scale * h * h, gu = c_.gamma * scale * h;
  const int nf = static_cast<int>(free_.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(nf, nf) - bq * Jq_ - gu * Ju_;
  lu_.compute(M);
  factored_h_ = h;
  ++stats_.factorizations;
}

bool GeneralizedAlpha::iterate(double h) {
  if (!have_jacobian_) refresh_jacobian(h);
  if (!same_step(factored_h_, h)) factor(h);
  const double scale = (1 - c_.alpha_f) / (1 - c_.alpha_m);
  const double bq = c_.beta * scale * h * h, gu = c_.gamma * scale * h;
  const int nf = static_cast<int>(free_.size());
  predict(h);
  Eigen::VectorXd r(nf);
  double previous = 0;
  const bool fixed = o_.fixed_iterations > 0;
  const int most = fixed ? o_.fixed_iterations : o_.max_iterations;
  for (int it = 1; it <= most; ++it) {
    set_iterate(h);
    ++stats_.iterations;
    const SimTK::Vector& ud = s_.getUDot();
    if (!finite(ud)) return false;
    for (int k = 0; k < nf; ++k) r[k] = udot_free(k) - xall_[free_[k]];
    const Eigen::VectorXd dx = lu_.solve(r);
    for (int i = 0; i < ud.size(); ++i) {
      if (!is_free_[i]) xall_[i] = ud[i];  // prescribed speeds: their known udot
    }
    double dmax = 0;
    for (int k = 0; k < nf; ++k) {
      xall_[free_[k]] += dx[k];
      dmax = std::max(dmax, std::abs(dx[k]) * weight_[k]);
    }
    // A speed error e adds h e to the next step's positions: it is held to
    // position_tolerance / h.
    const double norm = std::max(bq, gu * h) * dmax / o_.position_tolerance;
    if (!std::isfinite(norm)) return false;
    const double theta = it == 1 ? 0 : norm / previous;
    const bool converged = it == 1 ? norm <= 1 : theta < 1 && theta / (1 - theta) * norm <= 1;
    if (fixed && o_.smooth) {
      if (it == o_.fixed_iterations) return true;
      previous = norm;
      continue;
    }
    if (it > 1 && !(theta < o_.max_contraction)) return false;
    if (fixed && it == o_.fixed_iterations) {
      // The step is the method's: done after exactly these iterations
      // unless far (kFixedSlack) from the tolerance (then redone), never
      // cut by the tolerance itself (which would make the step depend on
      // the iterate's noise).
      return (it == 1 ? norm : theta / (1 - theta) * norm) <= kFixedSlack;
    }
    if (!fixed && converged) return true;
    previous = norm;
  }
  return false;
}

void GeneralizedAlpha::accept(double h) {
  const double am = c_.alpha_m, af = c_.alpha_f, b = c_.beta, g = c_.gamma;
  const int nu = q0_.size();
  SimTK::Vector zd = s_.getZDot();  // at the last iterate
  SimTK::Vector& q = s_.updQ();
  SimTK::Vector& u = s_.updU();
  for (int i = 0; i < nu; ++i) {
    const double a1 = ((1 - af) * xall_[i] + af * ud0_[i] - am * a0_[i]) / (1 - am);
    q[i] = q0_[i] + h * u0_[i] + h * h * ((0.5 - b) * a0_[i] + b * a1);
    u[i] = u0_[i] + h * ((1 - g) * a0_[i] + g * a1);
    a0_[i] = a1;
  }
  SimTK::Vector& z = s_.updZ();
  for (int i = 0; i < z.size(); ++i) z[i] = z0_[i] + 0.5 * h * (zd0_[i] + zd[i]);
  s_.updTime() = t0_ + h;
  if (constrained_) {
    system_.prescribe(s_);
    SimTK::ProjectOptions options(o_.constraint_tolerance);
    options.setOption(SimTK::ProjectOptions::LocalOnly);
    SimTK::ProjectResults rq, ru;
    SimTK::Vector no_estimate;
    system_.projectQ(s_, no_estimate, options, rq);
    system_.realize(s_, SimTK::Stage::Velocity);
    system_.projectU(s_, no_estimate, options, ru);
    if (rq.getAnyChangeMade() || ru.getAnyChangeMade()) ++stats_.projections;
  } else {
    // Nothing to project: the prescribed motion waits for the state's
    // next reader (finish()), since the next step's place() sets it again
    // and the free coordinates' update never reads the prescribed ones'.
    pending_ = true;
  }
  t0_ = s_.getTime();
  q0_ = s_.getQ();
  u0_ = s_.getU();
  z0_ = s_.getZ();
  ud_previous_ = ud0_;
  h_previous_ = h;
  for (int i = 0; i < nu; ++i) ud0_[i] = xall_[i];
  zd0_ = zd;
  jacobian_fresh_ = false;
  ++stats_.steps;
  ++index_;
}

bool GeneralizedAlpha::attempt(double h) {
  if (o_.jacobian_interval > 0 && index_ % o_.jacobian_interval == 0 && !jacobian_fresh_) refresh_jacobian(h);
  if (iterate(h)) return true;
  if (jacobian_fresh_ && same_step(jacobian_h_, h)) return false;  // fresh for this very step
  refresh_jacobian(h);
  return iterate(h);
}

bool GeneralizedAlpha::step(double h) {
  if (!(h > 0) || !std::isfinite(h)) throw std::invalid_argument("GeneralizedAlpha::step: expected h > 0");
  // Halving: a stack of the pieces still to take, each with its depth.
  std::vector<std::pair<double, int>> todo{{h, 0}};
  try {
    while (!todo.empty()) {
      const auto [piece, depth] = todo.back();
      todo.pop_back();
      if (attempt(piece)) {
        accept(piece);
        continue;
      }
      if (depth >= o_.max_halvings) {
        restore();
        message_ = "generalized-alpha: Newton did not converge with the step halved " + std::to_string(depth) +
                   " times (h = " + std::to_string(piece) + " s)";
        return false;
      }
      ++stats_.halvings;
      todo.push_back({0.5 * piece, depth + 1});
      todo.push_back({0.5 * piece, depth + 1});
    }
  } catch (const std::exception& e) {
    restore();
    message_ = std::string("generalized-alpha: Simbody failed (") + e.what() + ")";
    for (char& c : message_) c = c == '\n' ? ' ' : c;
    return false;
  }
  if (!finite(s_.getY())) {
    message_ = "generalized-alpha: NaN or Inf in the state";
    return false;
  }
  return true;
}

bool GeneralizedAlpha::step_to(double t, double h_max) {
  const double span = t - t0_;
  if (!(span > 0)) return true;
  const int n = whole_steps(span, h_max);
  for (int k = 0; k < n; ++k) {
    const double h = k + 1 == n ? t - t0_ : span / n;
    if (!step(h)) return false;
  }
  return true;
}

void GeneralizedAlpha::restore() {
  s_.updTime() = t0_;
  s_.updQ() = q0_;
  s_.updU() = u0_;
  s_.updZ() = z0_;
  pending_ = true;
  finish();
  realized_ = false;
}

void GeneralizedAlpha::finish() {
  if (!pending_) return;
  system_.prescribe(s_);
  system_.realize(s_, SimTK::Stage::Velocity);
  pending_ = false;
}

const SimTK::State& GeneralizedAlpha::state() {
  finish();
  return s_;
}

const SimTK::State& GeneralizedAlpha::realized_state() {
  finish();
  if (!realized_) {
    system_.realize(s_, SimTK::Stage::Acceleration);
    ++stats_.realizations;
    realized_ = true;
  }
  return s_;
}

}  // namespace flexcrank::simbody
