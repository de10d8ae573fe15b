#include "stepping.h"

#include <algorithm>
#include <cmath>

#include "flexcrank/simbody/planar_mechanism.h"
#include "run_support.h"

namespace flexcrank::simbody::internal {

namespace {

// The place of joint's first q in the state's Y = (q, u, z).
int y_index(const SimTK::MobilizedBody& joint, const SimTK::State& s) {
  return s.getQStart(joint.getMatterSubsystem().getMySubsystemIndex()) + joint.getFirstQIndex(s);
}

// Internal steps between two checks of the CPU cap: CPodes', and
// generalized-alpha's (whose steps cost 50 us to a few ms).
constexpr int kStepsBetweenChecks = 20000, kAlphaStepsPerCheck = 16;

// step() with the integrator's printing captured (capture may be null);
// what it throws becomes an integrator failure, "who failed (what)", at the
// time at() gives then.
template <class Step, class At>
auto captured(StderrCapture* capture, const std::string& who, Step step, At at) -> decltype(step()) {
  if (capture) capture->start();
  try {
    auto result = step();
    if (capture) capture->stop();
    return result;
  } catch (const std::exception& e) {
    if (capture) capture->stop();
    std::string w = e.what();
    std::replace(w.begin(), w.end(), '\n', ' ');
    throw StepFailure(StepFailureKind::integrator_failed, who + " failed (" + w.substr(0, 160) + ")", at());
  }
}

}  // namespace

StepFailure::StepFailure(StepFailureKind k, const std::string& why, double at, double v)
    : std::runtime_error(why + " at t = " + fmt(at) + " s"), kind(k), reason(why), t(at), speed(v) {}

PlanarRunFailure::Kind failure_kind(StepFailureKind k) {
  switch (k) {
    case StepFailureKind::cpu_limit:
      return PlanarRunFailure::Kind::cpu_limit;
    case StepFailureKind::non_finite:
      return PlanarRunFailure::Kind::non_finite;
    case StepFailureKind::stalled:
      return PlanarRunFailure::Kind::stalled;
    case StepFailureKind::integrator_failed:
      break;
  }
  return PlanarRunFailure::Kind::integrator_failed;
}

Stepping::Stepping(const SimTK::MultibodySystem& system, const SteppingSetup& setup, const SimTK::State& start)
    : system_(system), setup_(setup) {
  if (is_fixed_step(setup_.integrator)) {
    if (setup_.integrator == kRadau) {
      alpha_ = std::make_unique<RadauIIA>(system_, radau_options(setup_.alpha));
    } else {
      alpha_ = std::make_unique<GeneralizedAlpha>(system_, setup_.alpha.options);
    }
    alpha_->initialize(start);
  } else if (setup_.integrator == "cpodes") {
    cpodes_ = std::make_unique<CpodesStepper>(system_, setup_.accuracy);
    if (setup_.capture) setup_.capture->start();
    try {
      cpodes_->initialize(start);
    } catch (const std::exception& e) {
      if (setup_.capture) setup_.capture->stop();
      throw StepFailure(StepFailureKind::integrator_failed, e.what(), start.getTime());
    }
    if (setup_.capture) setup_.capture->stop();
  } else {
    integ_ = make_integrator(setup_.integrator, system_);
    set_accuracy(*integ_, setup_.accuracy);
    if (setup_.every_step) {
      integ_->setReturnEveryInternalStep(true);
    } else {
      integ_->setInternalStepLimit(kStepsBetweenChecks);  // return often enough to check the CPU cap
    }
    if (setup_.capture) setup_.capture->start();
    integ_->initialize(start);
    if (setup_.capture) setup_.capture->stop();
  }
  system_.realize(present(), SimTK::Stage::Acceleration);
}

Stepping::~Stepping() = default;

const SimTK::State& Stepping::present() const {
  if (alpha_) return alpha_->realized_state();
  return cpodes_ ? cpodes_->state() : integ_->getState();
}

void Stepping::add_stats_to(IntegratorStats& st) const {
  if (alpha_) {
    add_stats(st, alpha_->stats());
  } else if (cpodes_) {
    cpodes_->add_stats_to(st);
  } else {
    add_stats(st, *integ_);
  }
}

void Stepping::check_cpu(double t) const {
  if (cpu_seconds() - setup_.cpu0 > setup_.max_cpu_s) {
    throw StepFailure(StepFailureKind::cpu_limit, "CPU limit of " + fmt(setup_.max_cpu_s) + " s reached", t);
  }
}

void Stepping::to_time(double t) {
  interpolated_ = false;
  if (alpha_) {
    const double span = t - alpha_->time();
    const int n = span > 0 ? whole_steps(span, setup_.alpha.h_max) : 0;
    // Without every_step only the last step is realized and reported: the
    // method needs no realization of the accepted state (a step's udot is
    // its own unknown), and one would cost a quarter of its realizations
    // (n = 4 at 1,000 steps a revolution: 800 of 3,273).
    for (int k = 0; k < n; ++k) {
      const bool last = k + 1 == n;
      alpha_step(last ? t - alpha_->time() : span / n, false, last || setup_.every_step);
    }
  } else {
    trail_.push(present(), false);
    cpodes_to(t);
  }
  check_finite();
}

void Stepping::check_finite() const {
  const SimTK::State& s = present();
  if (!finite(s.getY())) throw StepFailure(StepFailureKind::non_finite, "NaN or Inf in the state", s.getTime());
}

// CPodes (CpodesStepper) to t, every report passed to on_step.
void Stepping::own_cpodes_to(double t) {
  while (cpodes_->time() < t) {
    check_cpu(cpodes_->time());
    const bool there = captured(
        setup_.capture, "CPodes", [&] { return cpodes_->step_to(t, setup_.every_step ? 1 : kStepsBetweenChecks); },
        [&] { return cpodes_->time(); });
    if (setup_.every_step || there) reported(cpodes_->state());
  }
}

// The error-controlled integrator to t, every report passed to on_step.
void Stepping::cpodes_to(double t) {
  if (cpodes_) return own_cpodes_to(t);
  const std::string who = setup_.integrator == "cpodes" ? "CPodes" : setup_.integrator;
  while (integ_->getTime() < t) {
    check_cpu(integ_->getTime());
    const SimTK::Integrator::SuccessfulStepStatus status = captured(
        setup_.capture, who, [&] { return integ_->stepTo(t); }, [&] { return integ_->getTime(); });
    if (status == SimTK::Integrator::EndOfSimulation) {
      throw StepFailure(
          StepFailureKind::integrator_failed,
          who + " stopped (" + SimTK::Integrator::getTerminationReasonString(integ_->getTerminationReason()) + ")",
          integ_->getTime());
    }
    if (setup_.every_step || integ_->getTime() >= t) reported(integ_->getState());
  }
}

void Stepping::alpha_step(double h, bool landing, bool report) {
  // The process's CPU clock is a system call, 2% of a step at 5 node
  // bodies: read every kAlphaStepsPerCheck steps.
  if (alpha_steps_++ % kAlphaStepsPerCheck == 0) check_cpu(alpha_->time());
  if (landing) trail_.push(alpha_->realized_state(), true);
  if (!alpha_->step(h)) throw StepFailure(StepFailureKind::integrator_failed, alpha_->message(), alpha_->time());
  if (report) reported(alpha_->realized_state());
}

void Stepping::reported(const SimTK::State& s) {
  system_.realize(s, SimTK::Stage::Acceleration);
  if (setup_.on_step) setup_.on_step(s);
}

void Stepping::to_angle(const SimTK::MobilizedBody& joint, const std::string& name, double target) {
  const double tolerance = 1e-12 * std::max(1.0, std::abs(target));
  double h_alpha = 0;  // generalized-alpha's step towards this target, planned from where it starts
  for (int it = 0; alpha_ || it < 50; ++it) {
    const SimTK::State& s = present();
    const double q = joint.getOneQ(s, 0), w = joint.getOneU(s, 0), a = joint.getOneUDot(s, 0);
    const double dth = target - q;
    if (std::abs(dth) <= tolerance) {
      interpolated_ = false;
      return;
    }
    if (dth < 0) return interpolate(joint, name, target);
    const double tau = time_to_turn(w, a, dth);
    if (!std::isfinite(tau)) {
      throw StepFailure(StepFailureKind::stalled,
                        "joint '" + name + "' stalled (speed " + fmt(w) + ", acceleration " + fmt(a) + ")", s.getTime(),
                        w);
    }
    if (alpha_) {
      if (!(h_alpha > 0)) {
        h_alpha = alpha_landing_step(w, a, dth, setup_.alpha_steps_per_sample, setup_.alpha.h_max);
        if (!(h_alpha > 0)) h_alpha = setup_.alpha.h_max;
      }
      interpolated_ = false;
      alpha_step(h_alpha, true, true);
      check_finite();
    } else {
      to_time(s.getTime() + tau);
    }
  }
  throw StepFailure(StepFailureKind::integrator_failed, "joint '" + name + "' did not reach " + fmt(target) + " rad",
                    present().getTime());
}

// The state where joint's coordinate is `target` between the last two
// reports (internal::hermite_between).
void Stepping::interpolate(const SimTK::MobilizedBody& joint, const std::string& name, double target) {
  const SimTK::State& now = present();
  if (!hermite_between(trail_, now, y_index(joint, now), target, now, between_, alpha_ != nullptr)) {
    throw StepFailure(StepFailureKind::integrator_failed,
                      "joint '" + name + "' passed " + fmt(target) + " rad before the report", trail_.before.t);
  }
  system_.realize(between_, SimTK::Stage::Acceleration);
  interpolated_ = true;
}

}  // namespace flexcrank::simbody::internal
