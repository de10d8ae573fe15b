#include "cpodes_stepper.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>

namespace flexcrank::simbody::internal {

namespace {

using SimTK::CPodes;

// CPodes' name for a return flag (its string is the caller's to free),
// with the common failures in words.
std::string flag_name(CPodes& cpodes, int flag) {
  char* name = cpodes.getReturnFlagName(flag);
  std::string s = name ? name : "flag " + std::to_string(flag);
  std::free(name);
  const std::pair<const char*, const char*> words[] = {
      {"CP_ERR_FAILURE", "the error test failed repeatedly"},
      {"CP_CONV_FAILURE", "Newton's iteration failed repeatedly"},
      {"CP_TOO_MUCH_ACC", "the accuracy asked is below rounding"},
      {"CP_RHSFUNC_FAIL", "the equations could not be evaluated"},
      {"CP_FIRST_RHSFUNC_ERR", "the equations could not be evaluated"},
      {"CP_REPTD_RHSFUNC_ERR", "the equations could not be evaluated"},
  };
  for (const auto& [code, what] : words) {
    if (s == code) return s + ": " + what;
  }
  return s;
}

}  // namespace

class CpodesStepper::Equations : public SimTK::CPodesSystem {
 public:
  Equations(const SimTK::MultibodySystem& system, double accuracy, const SimTK::State& start)
      : system_(system), accuracy_(accuracy), s_(start) {
    nq_ = s_.getNQ();
    nu_ = s_.getNU();
    constrained_ = s_.getNQErr() + s_.getNUErr() > 0;
  }

  int explicitODE(SimTK::Real t, const SimTK::Vector& y, SimTK::Vector& ydot) const override {
    try {
      place(t, y);
      system_.realize(s_, SimTK::Stage::Acceleration);
    } catch (...) {
      return CPodes::RecoverableError;
    }
    ++realizations;
    ydot = s_.getYDot();
    return CPodes::Success;
  }

  // (t, y) with its prescribed motion set and, with constraints, projected
  // (locally) to the tolerance; the error estimate's normal part removed.
  int project(SimTK::Real t, const SimTK::Vector& y, SimTK::Vector& correction, SimTK::Real,
              SimTK::Vector& error) const override {
    try {
      s_.updTime() = t;
      s_.updY() = y;
      if (!project_state(s_, &error)) return CPodes::RecoverableError;
    } catch (...) {
      return CPodes::RecoverableError;
    }
    correction = s_.getY() - y;
    return CPodes::Success;
  }

  // Each component's tolerance: accuracy times the largest |y_i| so far
  // (CPodes calls this at the start of every step), plus accuracy / 10.
  int weight(const SimTK::Vector& y, SimTK::Vector& w) const override {
    if (largest_.size() != y.size()) {
      largest_.resize(y.size());
      largest_ = 0;
    }
    w.resize(y.size());
    for (int i = 0; i < y.size(); ++i) {
      largest_[i] = std::max(largest_[i], std::abs(y[i]));
      w[i] = 1 / (accuracy_ * largest_[i] + 0.1 * accuracy_);
    }
    return 0;
  }

  // s (time and Y set) with its prescribed motion and, with constraints,
  // projected; false when the projection fails. error: an estimate to
  // project too (nullptr: none).
  bool project_state(SimTK::State& s, SimTK::Vector* error) const {
    system_.realize(s, SimTK::Stage::Time);
    system_.prescribeQ(s);
    system_.realize(s, SimTK::Stage::Position);
    if (!constrained_) {
      system_.prescribeU(s);
      return true;
    }
    SimTK::ProjectOptions options(kConstraintToleranceFactor * accuracy_);
    options.setOption(SimTK::ProjectOptions::LocalOnly);
    SimTK::ProjectResults rq, ru;
    SimTK::Vector qerr, uerr;
    if (error) qerr = (*error)(0, nq_);
    system_.projectQ(s, qerr, options, rq);
    if (rq.getExitStatus() == SimTK::ProjectResults::FailedToConverge) return false;
    system_.prescribeU(s);
    system_.realize(s, SimTK::Stage::Velocity);
    if (error) uerr = (*error)(nq_, nu_);
    system_.projectU(s, uerr, options, ru);
    if (ru.getExitStatus() == SimTK::ProjectResults::FailedToConverge) return false;
    if (error) {
      (*error)(0, nq_) = qerr;
      (*error)(nq_, nu_) = uerr;
    }
    if (rq.getAnyChangeMade() || ru.getAnyChangeMade()) ++projections;
    return true;
  }

  mutable long realizations = 0, projections = 0;

 private:
  void place(double t, const SimTK::Vector& y) const {
    s_.updTime() = t;
    s_.updY() = y;
    system_.prescribe(s_);
  }

  const SimTK::MultibodySystem& system_;
  double accuracy_;
  mutable SimTK::State s_;         // the working state
  mutable SimTK::Vector largest_;  // per component of Y, the largest |y_i| so far
  int nq_ = 0, nu_ = 0;
  bool constrained_ = false;
};

CpodesStepper::CpodesStepper(const SimTK::MultibodySystem& system, double accuracy)
    : system_(system), accuracy_(accuracy) {
  if (!(accuracy > 0) || !std::isfinite(accuracy)) {
    throw std::invalid_argument("CPodes: expected an accuracy > 0, got " + std::to_string(accuracy));
  }
}

CpodesStepper::~CpodesStepper() = default;

void CpodesStepper::initialize(const SimTK::State& start) {
  equations_ = std::make_unique<Equations>(system_, accuracy_, start);
  state_ = start;
  if (!equations_->project_state(state_, nullptr))
    throw std::runtime_error("CPodes: the start's constraints failed to project");
  system_.realize(state_, SimTK::Stage::Acceleration);
  ++equations_->realizations;
  y_ = state_.getY();
  yp_ = state_.getYDot();
  t_internal_ = state_.getTime();
  cpodes_ = std::make_unique<SimTK::CPodes>(CPodes::ExplicitODE, CPodes::BDF, CPodes::Newton);
  double unused = accuracy_;
  int flag = cpodes_->init(*equations_, t_internal_, y_, yp_, CPodes::WeightFunction, accuracy_, &unused);
  if (flag == CPodes::Success) flag = cpodes_->setEwtFn();
  if (flag == CPodes::Success) flag = cpodes_->lapackDense(y_.size());
  if (flag == CPodes::Success) flag = cpodes_->setNonlinConvCoef(0.01);
  if (flag == CPodes::Success) flag = cpodes_->projDefine();
  if (flag != CPodes::Success)
    throw std::runtime_error("CPodes: initialization failed (" + flag_name(*cpodes_, flag) + ")");
}

// The reported state at (t, y), in place (a copied State would lose its
// realization).
void CpodesStepper::set_state(double t, const SimTK::Vector& y) {
  state_.updTime() = t;
  state_.updY() = y;
  if (!equations_->project_state(state_, nullptr))
    throw std::runtime_error("CPodes: a state's constraints failed to project");
  system_.realize(state_, SimTK::Stage::Acceleration);
  ++equations_->realizations;
}

bool CpodesStepper::step_to(double t, int max_steps) {
  for (int k = 0; k < max_steps; ++k) {
    if (t_internal_ >= t) break;
    double reached = 0;
    const int flag = cpodes_->step(t, &reached, y_, yp_, CPodes::OneStep);
    if (flag < 0) throw std::runtime_error(flag_name(*cpodes_, flag));
    t_internal_ = reached;
    if (reached < t && k + 1 == max_steps) {
      set_state(reached, y_);
      return false;
    }
  }
  if (t_internal_ < t) return false;  // max_steps < 1
  const int flag = cpodes_->getDky(t, 0, y_);
  if (flag < 0) throw std::runtime_error(flag_name(*cpodes_, flag));
  set_state(t, y_);
  return true;
}

void CpodesStepper::add_stats_to(IntegratorStats& st) const {
  if (!cpodes_) return;
  int steps = 0, failures = 0, iterations = 0, divergences = 0, jacobians = 0;
  cpodes_->getNumSteps(&steps);
  cpodes_->getNumErrTestFails(&failures);
  cpodes_->getNumNonlinSolvIters(&iterations);
  cpodes_->getNumNonlinSolvConvFails(&divergences);
  cpodes_->dlsGetNumJacEvals(&jacobians);
  st.steps += steps;
  st.attempts += steps + failures + divergences;
  st.realizations += equations_->realizations;
  st.error_test_failures += failures;
  st.projections += equations_->projections;
  st.iterations += iterations;
  st.convergence_failures += divergences;
  st.jacobians = std::max(st.jacobians, 0L) + jacobians;
}

}  // namespace flexcrank::simbody::internal
