#include "flexcrank/simbody/fixed_step.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "run_support.h"

namespace flexcrank::simbody {

namespace {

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

void add_stats(IntegratorStats& st, const FixedStepStats& a) {
  st.steps += a.steps;
  st.attempts += a.steps + a.halvings;
  st.realizations += a.realizations;
  st.projections += a.projections;
  st.iterations += a.iterations;
  st.jacobians = std::max(st.jacobians, 0L) + a.jacobians;
  st.factorizations = std::max(st.factorizations, 0L) + a.factorizations;
  st.halvings = std::max(st.halvings, 0L) + a.halvings;
}

NewtonVerdict newton_verdict(const FixedStepOptions& o, int it, double norm, double previous) {
  const bool fixed = o.fixed_iterations > 0;
  const double theta = it == 1 ? 0 : norm / previous;
  if (fixed && o.smooth) return it == o.fixed_iterations ? NewtonVerdict::converged : NewtonVerdict::more;
  if (it > 1 && !(theta < o.max_contraction)) return NewtonVerdict::failed;
  // The error left: the correction, times theta / (1 - theta) after the first.
  const double left = it == 1 ? norm : theta / (1 - theta) * norm;
  if (fixed && it == o.fixed_iterations) {
    // The step is the method's: done after exactly these iterations unless
    // far (kFixedSlack) from the tolerance (then redone), never cut by the
    // tolerance itself (which would make the step depend on the iterate's
    // noise).
    return left <= kFixedSlack ? NewtonVerdict::converged : NewtonVerdict::failed;
  }
  if (!fixed && left <= 1) return NewtonVerdict::converged;
  return it < (fixed ? o.fixed_iterations : o.max_iterations) ? NewtonVerdict::more : NewtonVerdict::failed;
}

FixedStepIntegrator::FixedStepIntegrator(const SimTK::MultibodySystem& system, std::string name,
                                         const FixedStepOptions& options)
    : system_(system),
      name_(std::move(name)),
      max_halvings_(options.max_halvings),
      constraint_tolerance_(options.constraint_tolerance) {
  if (!(options.position_tolerance > 0) || !(options.max_contraction > 0 && options.max_contraction < 1) ||
      options.max_iterations < 1 || options.max_halvings < 0 || options.fixed_iterations < 0 ||
      !(options.constraint_tolerance > 0)) {
    throw std::invalid_argument(name_ +
                                ": expected positive tolerances, a contraction in (0, 1), at least one iteration and "
                                "no negative halvings or iterations");
  }
}

void FixedStepIntegrator::begin(const SimTK::State& start, const std::vector<double>& weights,
                                const std::vector<int>& blocks, int bandwidth, const std::string& who) {
  s_ = start;
  system_.realize(s_, SimTK::Stage::Instance);
  system_.prescribe(s_);
  system_.project(s_, constraint_tolerance_);
  jacobian_.setup(system_, s_, weights, blocks, bandwidth, who);
  constrained_ = s_.getNQErr() + s_.getNUErr() > 0;
  pending_ = false;
  system_.realize(s_, SimTK::Stage::Acceleration);
  realized_ = true;
  t0_ = s_.getTime();
  q0_ = s_.getQ();
  u0_ = s_.getU();
  z0_ = s_.getZ();
  planned_ = 0;
  stats_ = FixedStepStats{};
  message_.clear();
}

bool FixedStepIntegrator::step(double h) {
  if (!(h > 0) || !std::isfinite(h)) throw std::invalid_argument(name_ + ": expected a step h > 0");
  std::vector<std::pair<double, int>> todo{{h, 0}};  // the pieces still to take, each with its depth
  try {
    while (!todo.empty()) {
      const auto [piece, depth] = todo.back();
      todo.pop_back();
      if (attempt(piece, depth == 0)) {
        accept(piece);
        continue;
      }
      if (depth >= max_halvings_) {
        restore();
        message_ = name_ + ": Newton did not converge with the step halved " + std::to_string(depth) +
                   " times (h = " + std::to_string(piece) + " s)";
        return false;
      }
      ++stats_.halvings;
      todo.push_back({0.5 * piece, depth + 1});
      todo.push_back({0.5 * piece, depth + 1});
    }
  } catch (const std::exception& e) {
    restore();
    message_ = name_ + ": Simbody failed (" + e.what() + ")";
    for (char& c : message_) c = c == '\n' ? ' ' : c;
    return false;
  }
  ++planned_;
  if (!internal::finite(s_.getY())) {
    message_ = name_ + ": NaN or Inf in the state";
    return false;
  }
  return true;
}

bool FixedStepIntegrator::step_to(double t, double h_max) {
  const double span = t - time();
  if (!(span > 0)) return true;
  const int n = whole_steps(span, h_max);
  for (int k = 0; k < n; ++k) {
    const double h = k + 1 == n ? t - time() : span / n;
    if (!step(h)) return false;
  }
  return true;
}

void FixedStepIntegrator::settle() {
  if (constrained_) {
    system_.prescribe(s_);
    SimTK::ProjectOptions options(constraint_tolerance_);
    options.setOption(SimTK::ProjectOptions::LocalOnly);
    SimTK::ProjectResults rq, ru;
    SimTK::Vector no_estimate;
    system_.projectQ(s_, no_estimate, options, rq);
    system_.realize(s_, SimTK::Stage::Velocity);
    system_.projectU(s_, no_estimate, options, ru);
    if (rq.getAnyChangeMade() || ru.getAnyChangeMade()) ++stats_.projections;
  } else {
    // Nothing to project: the prescribed motion waits for the state's
    // next reader (finish()), since the next step sets it again and the
    // free coordinates' update never reads the prescribed ones'.
    pending_ = true;
  }
  t0_ = s_.getTime();
  q0_ = s_.getQ();
  u0_ = s_.getU();
  z0_ = s_.getZ();
  ++stats_.steps;
}

void FixedStepIntegrator::restore() {
  s_.updTime() = t0_;
  s_.updQ() = q0_;
  s_.updU() = u0_;
  s_.updZ() = z0_;
  pending_ = true;
  finish();
  realized_ = false;
}

void FixedStepIntegrator::finish() {
  if (!pending_) return;
  system_.prescribe(s_);
  system_.realize(s_, SimTK::Stage::Velocity);
  pending_ = false;
}

const SimTK::State& FixedStepIntegrator::state() {
  finish();
  return s_;
}

const SimTK::State& FixedStepIntegrator::realized_state() {
  finish();
  if (!realized_) {
    system_.realize(s_, SimTK::Stage::Acceleration);
    ++stats_.realizations;
    realized_ = true;
  }
  return s_;
}

void SpeedJacobian::setup(const SimTK::MultibodySystem& system, const SimTK::State& s,
                          const std::vector<double>& weights, const std::vector<int>& blocks, int bandwidth,
                          const std::string& who) {
  const int nu = s.getNU();
  if (s.getNQ() != nu) {
    throw std::invalid_argument(who + ": needs qdot = u, but the system has " + std::to_string(s.getNQ()) + " q and " +
                                std::to_string(nu) + " u");
  }
  SimTK::Vector e(nu, 0.0), qdot;
  for (int i = 0; i < nu; ++i) {
    e[i] = 1;
    system.getMatterSubsystem().multiplyByN(s, false, e, qdot);
    for (int k = 0; k < nu; ++k) {
      if (qdot[k] != e[k]) {
        throw std::invalid_argument(who + ": needs qdot = u, but speed " + std::to_string(i) +
                                    " is not the rate of coordinate " + std::to_string(i));
      }
    }
    e[i] = 0;
  }
  if (!weights.empty() && static_cast<int>(weights.size()) != nu) {
    throw std::invalid_argument(who + ": expected " + std::to_string(nu) + " weights, got " +
                                std::to_string(weights.size()));
  }
  if (!blocks.empty() && (static_cast<int>(blocks.size()) != nu || bandwidth < 0)) {
    throw std::invalid_argument(who + ": expected a block per coordinate (" + std::to_string(nu) +
                                ") and a bandwidth >= 0");
  }
  SimTK::Array_<SimTK::SystemUIndex> free;
  system.getFreeUIndex(s, free);
  free_.assign(free.begin(), free.end());
  is_free_.assign(nu, false);
  weight_.assign(free_.size(), 1.0);
  for (size_t k = 0; k < free_.size(); ++k) {
    is_free_[free_[k]] = true;
    if (!weights.empty()) weight_[k] = weights[free_[k]];
  }
  blocks_ = blocks;
  bandwidth_ = bandwidth;
  groups_.clear();
  const int nf = size();
  if (blocks_.empty()) {
    for (int j = 0; j < nf; ++j) groups_.push_back({j});
    return;
  }
  // Columns of blocks 2 bandwidth + 1 apart reach disjoint rows: colour a
  // column by its block modulo that and its place among its block's.
  const int period = 2 * bandwidth_ + 1;
  std::map<int, int> seen;                    // block -> free columns so far
  std::map<std::pair<int, int>, int> colour;  // (block mod period, place) -> group
  for (int j = 0; j < nf; ++j) {
    const int b = blocks_[free_[j]];
    const std::pair<int, int> key{((b % period) + period) % period, seen[b]++};
    auto it = colour.find(key);
    if (it == colour.end()) {
      it = colour.emplace(key, static_cast<int>(groups_.size())).first;
      groups_.emplace_back();
    }
    groups_[it->second].push_back(j);
  }
}

bool SpeedJacobian::reaches(int j, int k) const {
  if (blocks_.empty()) return true;
  return std::abs(blocks_[free_[j]] - blocks_[free_[k]]) <= bandwidth_;
}

int SpeedJacobian::compute(const SimTK::MultibodySystem& system, SimTK::State& s, Eigen::MatrixXd& Jq,
                           Eigen::MatrixXd& Ju) const {
  const int nf = size();
  Jq.resize(nf, nf);
  Ju.resize(nf, nf);
  const SimTK::Vector q = s.getQ(), u = s.getU();
  system.realize(s, SimTK::Stage::Acceleration);
  Eigen::VectorXd base(nf);
  for (int k = 0; k < nf; ++k) base[k] = s.getUDot()[free_[k]];
  // Every group's columns perturbed together (one realization per group
  // and kind), each column read from the rows its block reaches.
  for (const std::vector<int>& group : groups_) {
    for (int which = 0; which < 2; ++which) {
      SimTK::Vector& y = which == 0 ? s.updQ() : s.updU();
      const SimTK::Vector& y0 = which == 0 ? q : u;
      for (int j : group) y[free_[j]] += difference_step(y0[free_[j]]);
      system.realize(s, SimTK::Stage::Acceleration);
      Eigen::MatrixXd& J = which == 0 ? Jq : Ju;
      const SimTK::Vector& ud = s.getUDot();
      for (int j : group) {
        const double d = difference_step(y0[free_[j]]);
        for (int k = 0; k < nf; ++k) J(k, j) = reaches(j, k) ? (ud[free_[k]] - base[k]) / d : 0.0;
      }
      SimTK::Vector& back = which == 0 ? s.updQ() : s.updU();
      for (int j : group) back[free_[j]] = y0[free_[j]];
    }
  }
  return 2 * static_cast<int>(groups_.size()) + 1;
}

}  // namespace flexcrank::simbody
