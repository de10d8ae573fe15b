#include "flexcrank/simbody/generalized_alpha.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "run_support.h"

namespace flexcrank::simbody {

namespace {

using internal::finite;

}  // namespace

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
  const double ratio = period / interval;  // samples a period
  const int samples = std::max(1, static_cast<int>(std::lround(ratio)));
  if (a.jacobians_per_period > 0) {
    const double want = static_cast<double>(samples) / a.jacobians_per_period;
    int d = 1;
    for (int k = 1; k <= samples; ++k) {
      if (samples % k == 0 && std::abs(k - want) < std::abs(d - want)) d = k;
    }
    go.jacobian_interval = d * per_sample;
  }
  if (std::abs(ratio - samples) <= 1e-9 * ratio) plan.period_steps = per_sample * samples;
  // Smooth steps are never redone, so their Jacobian must stay good
  // without the refreshes of slow iterations: one every sample interval
  // (8 a period failed a step on the bundled compressor).
  if (go.smooth) go.jacobian_interval = per_sample;
  return plan;
}

RadauOptions radau_options(const AlphaPlan& plan) {
  RadauOptions ro;
  static_cast<FixedStepOptions&>(ro) = plan.options;
  ro.period_steps = plan.period_steps;
  return ro;
}

GeneralizedAlpha::GeneralizedAlpha(const SimTK::MultibodySystem& system, const GeneralizedAlphaOptions& options)
    : FixedStepIntegrator(system, "generalized-alpha", options), o_(options) {
  const double rho = o_.rho_infinity;
  if (!(rho >= 0 && rho <= 1) || o_.jacobian_interval < 0) {
    throw std::invalid_argument("GeneralizedAlpha: expected rho_infinity in [0, 1] and no negative Jacobian interval");
  }
  c_.alpha_m = (2 * rho - 1) / (rho + 1);
  c_.alpha_f = rho / (rho + 1);
  c_.gamma = 0.5 + c_.alpha_f - c_.alpha_m;
  c_.beta = 0.25 * (c_.gamma + 0.5) * (c_.gamma + 0.5);
}

void GeneralizedAlpha::initialize(const SimTK::State& start) {
  begin(start, o_.weights, o_.blocks, o_.bandwidth, "GeneralizedAlpha");
  ud0_ = s_.getUDot();
  zd0_ = s_.getZDot();
  a0_ = ud0_;
  h_previous_ = 0;
  index_ = 0;
  have_jacobian_ = jacobian_fresh_ = false;
  factored_h_ = 0;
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
  // At the step's predicted end: the chords there are turned by the
  // predictor's error only, not by a whole step (in Ground, the stiff
  // directions turn with them).
  predict(h);
  place(h);
  stats_.realizations += jacobian_.compute(system_, s_, Jq_, Ju_);
  ++stats_.jacobians;
  have_jacobian_ = jacobian_fresh_ = true;
  jacobian_h_ = h;
  factored_h_ = 0;
  realized_ = false;
}

void GeneralizedAlpha::factor(double h) {
  const double scale = (1 - c_.alpha_f) / (1 - c_.alpha_m);
  const double bq = c_.beta * scale * h * h, gu = c_.gamma * scale * h;
  const int nf = jacobian_.size();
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
  const int nf = jacobian_.size();
  predict(h);
  Eigen::VectorXd r(nf);
  double previous = 0;
  for (int it = 1;; ++it) {
    set_iterate(h);
    ++stats_.iterations;
    const SimTK::Vector& ud = s_.getUDot();
    if (!finite(ud)) return false;
    for (int k = 0; k < nf; ++k) r[k] = ud[jacobian_.index(k)] - xall_[jacobian_.index(k)];
    const Eigen::VectorXd dx = lu_.solve(r);
    for (int i = 0; i < ud.size(); ++i) {
      if (!jacobian_.is_free(i)) xall_[i] = ud[i];  // prescribed speeds: their known udot
    }
    double dmax = 0;
    for (int k = 0; k < nf; ++k) {
      xall_[jacobian_.index(k)] += dx[k];
      dmax = std::max(dmax, std::abs(dx[k]) * jacobian_.weight(k));
    }
    // A speed error e adds h e to the next step's positions: it is held to
    // position_tolerance / h.
    const double norm = std::max(bq, gu * h) * dmax / o_.position_tolerance;
    if (!std::isfinite(norm)) return false;
    const NewtonVerdict v = newton_verdict(o_, it, norm, previous);
    if (v != NewtonVerdict::more) return v == NewtonVerdict::converged;
    previous = norm;
  }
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
  settle();
  ud_previous_ = ud0_;
  h_previous_ = h;
  for (int i = 0; i < nu; ++i) ud0_[i] = xall_[i];
  zd0_ = zd;
  jacobian_fresh_ = false;
  ++index_;
}

bool GeneralizedAlpha::attempt(double h, bool /*whole*/) {
  if (o_.jacobian_interval > 0 && index_ % o_.jacobian_interval == 0 && !jacobian_fresh_) refresh_jacobian(h);
  if (iterate(h)) return true;
  if (jacobian_fresh_ && same_step(jacobian_h_, h)) return false;  // fresh for this very step
  refresh_jacobian(h);
  return iterate(h);
}

}  // namespace flexcrank::simbody
