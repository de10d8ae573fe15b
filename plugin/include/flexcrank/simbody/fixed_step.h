#pragma once
/// @file
/// What flexcrank's two fixed-step implicit integrators share
/// (generalized_alpha.h, radau_iia.h): their counters, their interface to
/// the time-stepping driver, and the finite-difference Jacobian of a Simbody
/// system's accelerations over its free (non-prescribed) coordinates and
/// speeds.

#include <string>
#include <vector>

#include <Simbody.h>
#include <Eigen/Core>

#include "flexcrank/simbody/integrators.h"

namespace flexcrank::simbody {

/// What both fixed-step methods take: Newton's tolerance, weights and
/// iterations, the Jacobian's sparsity, the halvings and the constraints'
/// projection.
struct FixedStepOptions {
  /// Newton converged when its last correction (times the contraction
  /// theta / (1 - theta) it shows) moves every q at the step's end by at
  /// most position_tolerance (absolute, in the state's units) and every u by
  /// at most position_tolerance / h (what a speed error adds to the next
  /// step's positions).
  double position_tolerance = 1e-11;
  /// Per coordinate (the state's q order; empty: all 1): what a unit of it
  /// weighs in those tests, e.g. a length for an angle, so that an angle's
  /// correction counts as the displacement it makes.
  std::vector<double> weights;
  /// Optional sparsity (empty: dense): per coordinate (q order) its block,
  /// e.g. the body it moves, with udot of a block depending only on the
  /// blocks at most `bandwidth` away (a beam's nodes: 1 for 2-node
  /// elements, 2 for 3-node ones). A Jacobian then costs
  /// 2 (2 bandwidth + 1) (largest block) + 1 realizations whatever the
  /// size, its columns perturbed in groups whose rows do not overlap.
  std::vector<int> blocks;
  int bandwidth = 0;
  /// A correction at most this fraction of the previous one counts as
  /// contracting; a slower iteration makes the Newton matrix again.
  double max_contraction = 0.8;
  int max_iterations = 6;  ///< per attempt, without fixed_iterations
  /// > 0: exactly this many iterations a step (redone with a fresh matrix
  /// only when a correction is not max_contraction of the one before, or
  /// the estimated error is kFixedSlack times the tolerance): a step is
  /// then a smooth function of the state it starts from, the same each
  /// time, what a periodic steady state (revolution differences, shooting's
  /// monodromy by differences) needs. 0: iterate to the tolerance.
  int fixed_iterations = 0;
  /// With fixed_iterations: never redo a step (no contraction or slack
  /// test; only a non-finite iterate fails it), so that a step is a smooth
  /// function of its start also where a nearby start would have crossed
  /// one of those thresholds: what a monodromy by differences needs, whose
  /// perturbed periods must be the same map as the unperturbed one.
  bool smooth = false;
  int max_halvings = 8;                 ///< of a step before giving up
  double constraint_tolerance = 1e-10;  ///< Simbody's project accuracy
};

/// With fixed iterations, how far above the tolerance the estimated error
/// after the last iteration may be before the step is redone.
inline constexpr double kFixedSlack = 100;

/// What Newton's iteration `it` (from 1) says, its correction `norm` in
/// tolerances and the previous one's `previous`: go on, converged (the
/// step is taken), or failed (contracting more slowly than
/// max_contraction, or with fixed iterations further than kFixedSlack
/// from the tolerance after the last).
enum class NewtonVerdict { more, converged, failed };
NewtonVerdict newton_verdict(const FixedStepOptions& o, int it, double norm, double previous);

/// A fixed-step integrator's counts since its initialize().
struct FixedStepStats {
  long steps = 0;           ///< accepted steps (halved ones count their halves)
  long iterations = 0;      ///< Newton iterations
  long realizations = 0;    ///< realize(Acceleration) calls, Jacobians included
  long jacobians = 0;       ///< finite-difference Jacobians
  long factorizations = 0;  ///< of the Newton matrix
  long halvings = 0;        ///< steps halved (no convergence)
  long projections = 0;     ///< steps after which Simbody projected q or u
};

/// Adds a's counts to st (its attempts: steps plus halvings).
void add_stats(IntegratorStats& st, const FixedStepStats& a);

/// Whether steps a and b are the same to rounding (1e-12 of b): a matrix
/// made for one serves the other.
bool same_step(double a, double b);

/// The fewest equal steps of at most h_max that make `span` (at least 1):
/// a ratio within 1e-6 of a whole number counts as that number, which spares
/// the rounding of a span taken as a difference of two times.
int whole_steps(double span, double h_max);

/// The finite-difference Jacobian of udot over a system's free coordinates
/// and speeds (those Simbody does not prescribe), for systems with qdot = u
/// (every mobilizer with as many q as u and N = I: Pin, Slider, Planar,
/// Translation, ...).
class SpeedJacobian {
 public:
  /// Reads the free speeds from `s` (realized through Instance) and checks
  /// qdot = u. `weights` (empty, or one per coordinate) says what a unit of
  /// each coordinate weighs in a convergence test; `blocks` (empty, or one
  /// per coordinate) with `bandwidth` says that udot of a block depends
  /// only on the blocks at most `bandwidth` away, so that columns of blocks
  /// 2 bandwidth + 1 apart are perturbed together. `who` names the
  /// integrator in the messages.
  /// @throws std::invalid_argument when qdot != u or the options do not fit.
  void setup(const SimTK::MultibodySystem& system, const SimTK::State& s, const std::vector<double>& weights,
             const std::vector<int>& blocks, int bandwidth, const std::string& who);
  int size() const { return static_cast<int>(free_.size()); }
  int index(int k) const { return free_[k]; }  ///< the k-th free speed's index in u (and q)
  bool is_free(int i) const { return is_free_[i]; }
  double weight(int k) const { return weight_[k]; }
  /// Jq = d udot_free / d q_free and Ju = d udot_free / d u_free at `s`
  /// (its time, q and u set, prescribed motion applied). Leaves `s` at the
  /// same q and u (no longer realized); returns the realizations it made (2
  /// per group of columns, plus the base).
  int compute(const SimTK::MultibodySystem& system, SimTK::State& s, Eigen::MatrixXd& Jq, Eigen::MatrixXd& Ju) const;

 private:
  bool reaches(int j, int k) const;  // column j can change row k
  std::vector<int> free_, blocks_;
  std::vector<bool> is_free_;
  std::vector<double> weight_;
  std::vector<std::vector<int>> groups_;  // free columns perturbed together
  int bandwidth_ = 0;
};

/// A fixed-step integrator of a Simbody system, as the runs drive it: the
/// accepted state and what every such method does with it (halving a step
/// Newton cannot take, projecting the constraints after a step, reading the
/// state out). A method supplies initialize() (calling begin()), an attempt
/// at a step and its acceptance (ending with settle()).
class FixedStepIntegrator {
 public:
  virtual ~FixedStepIntegrator() = default;
  /// Starts from `start` (prescribed motion applied, constraints
  /// projected, realized through Acceleration).
  /// @throws std::invalid_argument for a system the method cannot take.
  virtual void initialize(const SimTK::State& start) = 0;
  /// One step of length h > 0, halved (up to max_halvings times) where
  /// Newton does not converge. False on failure (no convergence, a
  /// non-finite state, or Simbody throwing): message() says why, and the
  /// state stays at the last accepted step.
  /// @throws std::invalid_argument for h not positive and finite.
  bool step(double h);
  /// Steps of equal length, at most h_max, to time t exactly.
  bool step_to(double t, double h_max);
  /// The last accepted state (time, q, u, z), realized through Velocity.
  const SimTK::State& state();
  /// The same, realized through Acceleration (one more realization when
  /// the last Newton iterate was not exactly this state).
  const SimTK::State& realized_state();
  double time() const { return s_.getTime(); }
  const std::string& message() const { return message_; }
  const FixedStepStats& stats() const { return stats_; }

 protected:
  /// `name` says who failed in message().
  /// @throws std::invalid_argument for options out of range.
  FixedStepIntegrator(const SimTK::MultibodySystem& system, std::string name, const FixedStepOptions& options);
  /// initialize()'s common part: s_ from `start`, its prescribed motion
  /// set, its constraints projected, the free speeds read
  /// (SpeedJacobian::setup), realized through Acceleration; the accepted
  /// step (t0_, q0_, u0_, z0_) there, and the counts cleared.
  void begin(const SimTK::State& start, const std::vector<double>& weights, const std::vector<int>& blocks,
             int bandwidth, const std::string& who);
  /// An attempt at a step of h from the accepted state (`whole`: the step
  /// step() was asked for, not a piece of a halved one). False: Newton did
  /// not converge.
  virtual bool attempt(double h, bool whole) = 0;
  /// Makes the attempted step of h the accepted one, ending with settle().
  virtual void accept(double h) = 0;
  /// accept()'s common end, with s_ at the new step's time, q, u and z:
  /// the constraints projected (or, with none in use, the prescribed motion
  /// left for the state's next reader, since the next step sets it anyway),
  /// the accepted step recorded and counted.
  void settle();
  void restore();  // s_ back at the accepted state
  void finish();   // a pending accepted state's prescribed motion set, realized through Velocity

  const SimTK::MultibodySystem& system_;
  SpeedJacobian jacobian_;  // the free speeds, their weights and Jacobian
  SimTK::State s_;          // the working state: the accepted one between steps
  bool realized_ = false;   // s_ realized through Acceleration at the accepted q, u
  bool constrained_ = false;
  bool pending_ = false;        // accepted, its prescribed motion not yet set
  SimTK::Vector q0_, u0_, z0_;  // the accepted step n
  double t0_ = 0;
  long planned_ = 0;  // steps taken through step()
  FixedStepStats stats_;
  std::string message_;

 private:
  std::string name_;
  int max_halvings_;
  double constraint_tolerance_;
};

}  // namespace flexcrank::simbody
