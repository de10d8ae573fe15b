#pragma once
// The one time-stepping driver of the runs (not installed: shared by the
// slider-crank's run, corotational_run.cpp, and the planar mechanism's,
// planar_run.cpp): CPodes, another Simbody integrator or generalized-alpha
// from a start state, to report times or until a joint's coordinate reaches
// a value, with the CPU cap and the checks every run makes. A failure is a
// StepFailure; the callers report it their way.

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include <Simbody.h>

#include "angle_landing.h"
#include "cpodes_stepper.h"
#include "flexcrank/simbody/generalized_alpha.h"
#include "flexcrank/simbody/integrators.h"
#include "flexcrank/simbody/planar_mechanism.h"

namespace flexcrank::simbody::internal {

/// Why a stepping stopped.
enum class StepFailureKind {
  cpu_limit,          ///< the CPU cap reached
  non_finite,         ///< NaN or Inf in the state
  stalled,            ///< the joint to land on neither turns nor accelerates forwards
  integrator_failed,  ///< the integrator threw, gave up or did not land
};

/// A stepping's failure: `reason` in words, `t` when (what() is
/// "reason at t = ... s").
class StepFailure : public std::runtime_error {
 public:
  StepFailure(StepFailureKind kind, const std::string& reason, double t, double speed = 0);
  StepFailureKind kind;
  std::string reason;
  double t;
  double speed;  ///< stalled: the joint's speed then
};

/// The planar runs' failure kind of a stepping's failure (the slider-crank's
/// statuses follow it too).
PlanarRunFailure::Kind failure_kind(StepFailureKind k);

/// How to step: the integrator and its settings.
struct SteppingSetup {
  /// kGeneralizedAlpha ("generalized-alpha"), kRadau ("radau"), "cpodes" (CpodesStepper:
  /// CPodes with flexcrank's error weights), or another make_integrator()
  /// name.
  std::string integrator = "cpodes";
  double accuracy = 1e-10;         ///< the error-controlled integrators' (set_accuracy)
  AlphaPlan alpha;                 ///< the fixed-step methods' options and step
  int alpha_steps_per_sample = 1;  ///< the fixed-step methods' steps per sample interval, for landings
  /// The integrators report every internal step to on_step; else only
  /// report times are seen (and every 20,000 internal steps of the
  /// error-controlled ones, for the CPU cap). generalized-alpha landing on a
  /// joint's angle reports every step (its landing needs them).
  bool every_step = false;
  double cpu0 = 0, max_cpu_s = 600;  ///< the CPU cap: process CPU time from cpu0 [s]
  StderrCapture* capture = nullptr;  ///< where CPodes' warnings go (none: they are shown)
  /// Called with every state the integrator reports (realized through
  /// Acceleration); may throw to stop the run. May be empty.
  std::function<void(const SimTK::State&)> on_step;
};

/// One integration from a start state.
class Stepping {
 public:
  Stepping(const SimTK::MultibodySystem& system, const SteppingSetup& setup, const SimTK::State& start);
  ~Stepping();
  Stepping(const Stepping&) = delete;
  Stepping& operator=(const Stepping&) = delete;

  /// The last target reached, through Acceleration: the integrator's
  /// report, or a state interpolated between its last two reports.
  const SimTK::State& state() const { return interpolated_ ? between_ : present(); }

  /// Integrates to time t. @throws StepFailure
  void to_time(double t);

  /// Integrates until the first q of `joint` (named `name` in messages)
  /// reaches `target` from below, to 1e-12 of it: steps in time predicted
  /// from its speed and acceleration (internal::time_to_turn), an
  /// overshoot interpolated between the last two reports
  /// (internal::hermite_between). generalized-alpha takes the equal steps
  /// internal::alpha_landing_step plans across each sample interval and
  /// interpolates the sample: its acceleration-like variable and predictor
  /// do not survive steps of a billionth of the others, and the
  /// interpolation's error, O(h^4), is below the method's.
  /// @throws StepFailure
  void to_angle(const SimTK::MobilizedBody& joint, const std::string& name, double target);

  /// Adds the integrator's counts to st.
  void add_stats_to(IntegratorStats& st) const;

 private:
  const SimTK::State& present() const;
  void check_cpu(double t) const;
  void check_finite() const;
  void cpodes_to(double t);
  void own_cpodes_to(double t);
  // One generalized-alpha step of h; with `landing` its start is kept in
  // the trail, and with `report` its end is realized and reported.
  void alpha_step(double h, bool landing, bool report);
  void reported(const SimTK::State& s);
  void interpolate(const SimTK::MobilizedBody& joint, const std::string& name, double target);

  const SimTK::MultibodySystem& system_;
  SteppingSetup setup_;
  // one of the three
  std::unique_ptr<SimTK::Integrator> integ_;
  std::unique_ptr<CpodesStepper> cpodes_;
  std::unique_ptr<FixedStepIntegrator> alpha_;  // generalized-alpha or Radau IIA
  SimTK::State between_;                        // interpolated, when interpolated_
  bool interpolated_ = false;
  long alpha_steps_ = 0;  // generalized-alpha steps taken, for the CPU checks
  ReportTrail trail_;     // the integrator's reports before its present one
};

}  // namespace flexcrank::simbody::internal
