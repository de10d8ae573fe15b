#pragma once
/// @file
/// A fixed-step implicit integrator of fifth order for Simbody multibody
/// systems: the three-stage Radau IIA collocation method (Hairer and
/// Wanner, Solving ODEs II, IV.5), L-stable and stiffly accurate, written
/// for the second-order form q' = u, u' = udot(t, q, u), with a simplified
/// Newton iteration whose matrices are kept for every step of a period.
///
/// Simbody computes everything mechanical: every stage of every iterate is
/// a state whose accelerations come from realize(Acceleration). The
/// unknowns are the free speeds' accelerations A_i at the stages
/// t_n + c_i h (c = (4 - sqrt 6) / 10, (4 + sqrt 6) / 10, 1), and with the
/// method's matrix a_ij
///
///     U_i = u_n + h sum_j a_ij A_j
///     Q_i = q_n + c_i h u_n + h^2 sum_j (a^2)_ij A_j
///     R_i(A) = A_i - udot(t_n + c_i h, Q_i, U_i) = 0
///
/// and the step ends at the last stage (c_3 = 1): q_(n+1) = Q_3,
/// u_(n+1) = U_3. z states (work ledgers, say) follow the same quadrature,
/// z_(n+1) = z_n + h sum_j a_3j zdot_j. Newton's matrix
/// I - h^2 a^2 (x) J_q - h a (x) J_u (J = d udot / d(q, u) by finite
/// differences, SpeedJacobian) is block-diagonalised by the eigenvectors
/// of a into one real and one complex block of the size of the free
/// speeds (Hairer and Wanner's transformation), each factored once. The
/// iteration starts from the previous step's collocation polynomial of the
/// speeds, extrapolated (as Hairer and Wanner's RADAU5 extrapolates its
/// stage values).
///
/// A period's Newton matrices: when the steps repeat with a period of
/// period_steps steps (a crank at a prescribed speed, or a motor's steps
/// planned at the same angles every turn), the matrix of each step of the
/// period is made once, at the step's middle stage, and reused at the same
/// step of every later period; it is made again only when Newton contracts
/// too slowly with it, or when the step is more than 1% off the one it was
/// made for (a motor's planned steps move while its speed settles). A
/// beam's stiff directions turn with its chords, so a matrix kept across
/// steps ages with the turn; one kept per place in the period does not. The
/// matrices take 3 N^2 doubles a step (N free speeds): 11 MB for 200 steps
/// at 49 free speeds.
///
/// A period's leads: with the same period, each step also keeps its
/// converged stages, and the next period's same step starts Newton from
/// them (its lead) instead of the extrapolation once they promise to be
/// closer: when they moved less between their last two visits than the
/// extrapolation's first correction was at its last. A first correction
/// within the tolerance then ends the iteration, if the step's matrix last
/// contracted by 0.03 or better, so that what one iteration leaves, and
/// what it carries into the next period, stays far below the tolerance and
/// the period's own contraction. At a periodic steady state the lead is
/// the step's own solution: steps take one iteration, three realizations,
/// instead of two, and where the corrections vanish the collocation
/// equations hold, so the steady state is the one the iteration to
/// convergence finds. A transient far from periodic keeps the
/// extrapolation. Shooting (smooth) does without leads: its perturbed
/// periods must be the same map of their start.
///
/// Needs qdot = u (as GeneralizedAlpha); initialize() refuses other
/// systems.

#include <cmath>
#include <string>
#include <vector>

#include <Simbody.h>
#include <Eigen/Core>
#include <Eigen/LU>

#include "flexcrank/simbody/fixed_step.h"

namespace flexcrank::simbody {

/// The runs' default steps a period for Radau IIA: one a sample at
/// `corotational`'s 200 samples a revolution, where its steady-state error
/// on the lightly damped default rod is 1.1e-7 of the response, seventy
/// times below generalized-alpha's at 1,000 steps (docs/benchmarks.md).
inline constexpr int kRadauSteps = 200;

/// Radau IIA's options: the fixed-step methods' (FixedStepOptions), with
/// two fixed iterations by default, and its own.
struct RadauOptions : FixedStepOptions {
  RadauOptions() { fixed_iterations = 2; }
  /// > 0: the steps repeat every this many steps, and each keeps its own
  /// Newton matrix (see the file's comment). 0: one matrix, kept until
  /// Newton is slow.
  int period_steps = 0;
  /// The most the period's matrices may take; initialize() refuses more.
  double max_matrix_bytes = 1024.0 * 1024 * 1024;
  /// With period_steps and not smooth: each step of the period starts
  /// Newton from its own stages of the period before, and stops after one
  /// iteration when that one's correction is within the tolerance (see the
  /// file's comment).
  bool period_lead = true;
};

class RadauIIA : public FixedStepIntegrator {
 public:
  /// @throws std::invalid_argument for options out of range.
  RadauIIA(const SimTK::MultibodySystem& system, const RadauOptions& options = {});

  /// Starts from `start` (prescribed motion applied, constraints
  /// projected, realized through Acceleration).
  /// @throws std::invalid_argument when qdot != u for some mobilizer, or
  /// the period's matrices would take more than max_matrix_bytes.
  void initialize(const SimTK::State& start) override;

 private:
  // Newton's matrix for a step of h: its real and complex blocks, factored.
  struct NewtonMatrix {
    double h = 0;  // 0: none yet
    Eigen::PartialPivLU<Eigen::MatrixXd> real;
    Eigen::PartialPivLU<Eigen::MatrixXcd> complex;
    long attempt = -1;  // the attempt it was made in
    double theta = 1;   // the contraction last seen with it (a second correction over the first)
  };
  // A step of the period's stages the last time it was taken, the next
  // time's first iterate when it promises to be closer than the
  // extrapolation.
  struct Lead {
    double h = 0;  // 0: none yet
    Eigen::MatrixXd stages;
    double change = HUGE_VAL;  // how far the step's end moved between its last two visits, in tolerances
    double miss = HUGE_VAL;    // the extrapolation's first correction at its last, in tolerances
  };
  bool attempt(double h, bool whole) override;  // with the period's matrix of this step when whole
  void accept(double h) override;               // the step to stage 3: projected, the new step n
  // Newton from the lead or else the extrapolation; stages_ on success.
  bool iterate(double h, NewtonMatrix& m, const Lead* lead);
  bool residuals(double h, Eigen::MatrixXd& r);  // every stage realized; false: not finite
  double end_move(double h, const Eigen::MatrixXd& d) const;
  void remember(double h, Lead& lead) const;  // the accepted stages as the step's next lead
  void make(double h, NewtonMatrix& m);       // a fresh Jacobian at the predicted middle stage, factored
  void solve(const NewtonMatrix& m, const Eigen::MatrixXd& r, Eigen::MatrixXd& d) const;
  void set_stage(double h, int i);  // s_'s time, q, u at stage i of a step of h
  void place(double h, int i);      // the same with the prescribed motion applied
  void predict(double h);           // stages_ from the previous step's collocation polynomial of u

  RadauOptions o_;
  Eigen::MatrixXd stages_;           // nu x 3: the accelerations at the stages (free: the unknowns)
  Eigen::MatrixXd first_stages_;     // the first step's prediction: no acceleration (the prescribed ones' known)
  Eigen::MatrixXd previous_speeds_;  // nu x 4: the previous step's u at its start and its stages
  double h_previous_ = 0;            // the previous step (0: none)
  Eigen::MatrixXd zdots_;            // nz x 3: zdot at the stages' last iterate
  Eigen::MatrixXd Jq_, Ju_;
  std::vector<NewtonMatrix> period_;  // per step of the period (period_steps)
  NewtonMatrix loose_;                // halved steps', or every step's without a period
  std::vector<Lead> leads_;           // per step of the period, with period_lead
  Lead* lead_ = nullptr;              // the attempted step's, if any
  bool from_lead_ = false;            // the last iteration started from a lead
  double first_move_ = 0;             // its first correction, in tolerances
  long attempts_ = 0;
};

}  // namespace flexcrank::simbody
