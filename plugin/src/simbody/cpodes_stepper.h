#pragma once
// CPodes (the BDF code with projection that Simbody ships, SimTK::CPodes)
// driven directly instead of through SimTK::CPodesIntegrator, for the
// planar runs (not installed; stepping.cpp is its one user).
//
// What differs from Simbody's driver is the error weights. Simbody's holds
// every component y_i of Y = (q, u, z) to accuracy |y_i| + accuracy / 10,
// so a speed's tolerance shrinks tenfold each time it passes through zero.
// On a fine corotational mesh (17 node bodies, light damping) that lets
// CPodes fall into a trap: error-test failures in the angular speeds of the
// nodes next to the crank put it at order 1, where its step has to follow
// their overdamped modes (h ~ 1e-7 s against 1e-4 s normally), every
// second step fails and it does not climb back; the run ends at the CPU
// cap (docs/benchmarks.md, "The CPodes collapse"). Here each component is
// held to accuracy times the largest |y_i| it has had so far, plus
// accuracy / 10: the same tolerance as Simbody's where a component is at
// its largest, and one that does not tighten when it passes through zero.
//
// Everything else is Simbody's driver's: BDF with Newton iterations, a
// dense finite-difference Jacobian, the nonlinear convergence coefficient
// 0.01, the prescribed motion set at every evaluation, and the constraints
// projected after each step by Simbody's projectQ / projectU (local, to
// kConstraintToleranceFactor * accuracy) with the error estimate's normal
// part removed.

#include <memory>

#include <Simbody.h>

#include "flexcrank/simbody/integrators.h"

namespace flexcrank::simbody::internal {

class CpodesStepper {
 public:
  /// @throws std::invalid_argument for an accuracy that is not positive.
  CpodesStepper(const SimTK::MultibodySystem& system, double accuracy);
  ~CpodesStepper();
  CpodesStepper(const CpodesStepper&) = delete;
  CpodesStepper& operator=(const CpodesStepper&) = delete;

  /// Starts from `start`: prescribed motion set, constraints projected.
  /// @throws std::runtime_error when CPodes refuses the start.
  void initialize(const SimTK::State& start);
  /// Integrates towards t (> time()): true when at t (interpolated between
  /// internal steps), false after `max_steps` internal steps short of it
  /// (the state is then the last step's).
  /// @throws std::runtime_error when CPodes fails (its flag in words).
  bool step_to(double t, int max_steps);
  /// The present state, realized through Acceleration.
  const SimTK::State& state() const { return state_; }
  double time() const { return state_.getTime(); }
  /// Adds its counts since initialize() to st.
  void add_stats_to(IntegratorStats& st) const;

 private:
  class Equations;  // the SimTK::CPodesSystem: evaluations, projection, weights
  void set_state(double t, const SimTK::Vector& y);

  const SimTK::MultibodySystem& system_;
  double accuracy_;
  std::unique_ptr<Equations> equations_;
  std::unique_ptr<SimTK::CPodes> cpodes_;
  SimTK::State state_;  // the present one
  SimTK::Vector y_, yp_;
  double t_internal_ = 0;  // where CPodes' own steps have got to (>= time())
};

}  // namespace flexcrank::simbody::internal
