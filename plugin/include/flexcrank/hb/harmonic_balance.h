#pragma once
/// @file
/// Harmonic balance for the periodic linear system of a PeriodicModel.
///
/// Unknowns: complex harmonics X_k, k = 0..H, of
///   x(theta) = X_0 + sum_k 2 Re(X_k e^{i k theta})   (X_0 real),
/// i.e. c0 = X_0, a_k = -2 Im X_k, b_k = 2 Re X_k. Row k of the Galerkin
/// system is  sum_{m=-H..H} A_{k,m} X_m = F_k  with X_{-m} = conj(X_m) and
///   A_{k,m} = -m^2 Omega^2 M_{k-m} + i m Omega C_{k-m} + K_{k-m},
/// M_j, C_j, K_j the Fourier coefficients of M(t), C(t), K(t).
///
/// Two orderings of the unknowns, chosen per model by a cost estimate
/// (plan_solve; docs/benchmarks.md):
/// - harmonic-major: the coefficients of `linear` kinematics have harmonics
///   0 and 1 only, so the system is block-tridiagonal in k: it is solved by
///   block elimination from k = H down to k = 1, then a real N x N solve for
///   X_0 (the only real-linear row), in O(H N^3). `exact` kinematics: the
///   coefficients' series decay like rho^j with rho = lambda / (1 + sqrt(1 -
///   lambda^2)); the system is nearly dense. It is solved by a stationary
///   iteration preconditioned with its own block-tridiagonal part (harmonics
///   0 and +-1 of the exact coefficients), each sweep reducing the error by
///   about rho^2; a dense LU of the whole system is the fallback when the
///   iteration does not contract, and the reference for the singularity
///   check. Cheapest for few dofs (modal reduction, coarse meshes).
/// - node-major: the real unknowns (the PeriodicSolution rows c_0, a_k, b_k)
///   of each dof side by side, dofs in mesh order. The finite-element
///   coupling is nearest-neighbour, so the system is block-tridiagonal in
///   groups of dofs (a node's three, from the coefficients' sparsity) with
///   dense blocks of 3 (2H + 1): a block LU with pivoting across block rows
///   (BlockTridiagonalLU), O(n H^3) for n elements, for either kinematics.
///   Cheapest for fine meshes.
/// The coefficients are stored sparse (the entries any term can fill).

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flexcrank/hb/periodic_solution.h"
#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::hb {

/// rho = lambda / (1 + sqrt(1 - lambda^2)): the decay rate of the exact
/// kinematics' Fourier series (tan(phi) ~ sum rho^k sin(k theta)).
double coefficient_decay_rate(double lambda);

/// Samples per period (a power of two, at least `minimum` and > 2 J) such
/// that aliasing onto harmonics <= J of the exact kinematics' series
/// (decaying like rho^k) stays below 1e-17 relative: rho^(n - J) <= 1e-17.
int alias_free_samples(double lambda, int J, int minimum);

/// Truncation tolerance of the default number of harmonics.
inline constexpr double kDefaultHarmonicTolerance = 1e-12;

/// Default number of harmonics: the smallest H with rho^(H+1) <= tolerance,
/// clamped to [2, 64] (the response's harmonics decay like the forcing's,
/// away from resonances of the higher harmonics).
int default_harmonics(double lambda, double tolerance = kDefaultHarmonicTolerance);

/// The unknowns' order (see the file comment).
enum class Ordering { automatic, harmonic_major, node_major };
const char* to_string(Ordering o);

/// What one solve costs in either ordering, and the cheaper one.
struct SolvePlan {
  Ordering ordering = Ordering::harmonic_major;
  double harmonic_major_flops = 0, node_major_flops = 0;
  double harmonic_major_bytes = 0, node_major_bytes = 0;
  double flops() const { return ordering == Ordering::node_major ? node_major_flops : harmonic_major_flops; }
  double bytes() const { return ordering == Ordering::node_major ? node_major_bytes : harmonic_major_bytes; }
};

/// Cost model of a solve: N coordinates in consecutive groups of the given
/// sizes (the node-major block rows; they sum to N), `entries` structurally
/// non-zero coefficient entries, H harmonics. Flops: harmonic-major 19 H N^3
/// (complex block elimination) plus, for `exact`, about 7 sweeps of the
/// residual, 24 (2H+1)(H+1) N^2 each; node-major about 5 b^3 per group of b
/// real unknowns plus the assembly. Bytes: what either allocates, with the
/// dense fallback ((2H+1) N)^2 complex for harmonic-major `exact`.
SolvePlan plan_solve(const std::vector<int>& group_sizes, int entries, int H, mechanism::Kinematics k);

/// The groups and entries of a model's coordinates before it is built: for
/// nodal coordinates (no modal reduction) the rod's nodes, for modal ones
/// dense. @param N coordinates, @param nodal whether they are nodal dofs.
SolvePlan plan_solve(int N, bool nodal, int H, mechanism::Kinematics k);

/// Upper bound of the memory [bytes] a HarmonicBalance with N coordinates and
/// H harmonics allocates in the ordering it will choose (plan_solve):
/// O(n H^2) node-major. For refusing impossible requests up front.
double estimate_memory_bytes(int N, bool nodal, int H, mechanism::Kinematics k);

/// Rough CPU time [s] of one sweep point on the reference machine
/// (docs/benchmarks.md): plan_solve's flops at the rate measured by
/// bench_hb and, if asked, a Floquet analysis O(N^3) scaled from the
/// measured 2.3 ms at N = 12, doubled for safety; H = 0 counts Floquet
/// only. For refusing impossible requests up front.
double estimate_cpu_seconds(int N, bool nodal, int H, mechanism::Kinematics k, bool floquet);

enum class HbStatus {
  ok,
  singular,    ///< the Galerkin matrix is singular to working precision
  non_finite,  ///< NaN or Inf in the result
};
const char* to_string(HbStatus s);

struct HbResult {
  HbStatus status = HbStatus::ok;
  PeriodicSolution solution;
  /// "harmonic-major", "harmonic-major-iteration", "dense-lu" or "node-major"
  std::string method;
  int iterations = 0;  ///< preconditioned sweeps (exact kinematics)
  double update = 0;   ///< last relative update of the iteration
  /// Singularity indicator of the factorisation used: its smallest over
  /// largest pivot, or (where that ratio is below 1e-9) a 1-norm reciprocal
  /// condition estimate: per block of the harmonic-major elimination, of the
  /// whole node-major system; for the dense LU always its estimate.
  double rcond = 1;
};

class HarmonicBalance {
 public:
  /// Fourier-transforms the model's coefficients once (they depend on Omega
  /// only through powers of Omega). @param harmonics H in [1, 64].
  /// @param ordering automatic: the cheaper by plan_solve.
  /// @throws std::invalid_argument otherwise.
  HarmonicBalance(const mechanism::PeriodicModel& model, mechanism::Kinematics k, int harmonics,
                  Ordering ordering = Ordering::automatic);
  /// It keeps a reference to the model: a temporary would dangle.
  HarmonicBalance(const mechanism::PeriodicModel&& model, mechanism::Kinematics k, int harmonics,
                  Ordering ordering = Ordering::automatic) = delete;

  int harmonics() const { return H_; }
  int coefficient_harmonics() const { return J_; }
  int samples() const { return samples_; }
  mechanism::Kinematics kinematics() const { return k_; }
  /// The ordering every solve uses, and the estimates it was chosen by.
  Ordering ordering() const { return plan_.ordering; }
  const SolvePlan& plan() const { return plan_; }
  const mechanism::PeriodicModel& model() const { return model_; }

  /// Steady state at crank speed Omega [rad/s] (> 0). Thread-safe; each
  /// thread keeps the factorisation's storage (about plan().bytes() less the
  /// coefficients) for its next solve until the thread ends, so a sweep does
  /// not allocate per point.
  HbResult solve(double Omega) const;

  /// Relative threshold below which a factorisation counts as singular.
  static constexpr double kSingularRcond = 1e-13;

  /// Per-Omega coefficient harmonics (implementation detail).
  struct Blocks;

 private:
  void transform_coefficients();
  void find_pattern();
  Blocks combine(double Omega) const;
  HbResult solve_harmonic_major(const Blocks& b, std::vector<Eigen::VectorXcd>& X) const;
  HbResult solve_node_major(const Blocks& b, Eigen::MatrixXd& rows) const;
  void report(HbResult& result, const Eigen::MatrixXd& rows) const;

  const mechanism::PeriodicModel& model_;
  mechanism::Kinematics k_;
  int H_, J_, N_, samples_;
  // The structurally non-zero entries (row, column) of any coefficient
  // matrix, row-major, and the node-major groups: group g is coordinates
  // group_start_[g] .. group_start_[g + 1] - 1.
  std::vector<std::array<int, 2>> entries_;
  std::vector<int> group_start_;
  SolvePlan plan_;
  // coef_[g][p](j, e): harmonic j of entry e of the terms of group g (0 M,
  // 1 C, 2 K) with Omega power p; empty when the group has no such terms.
  std::array<std::array<Eigen::MatrixXcd, 3>, 3> coef_;
  std::vector<Eigen::VectorXcd> force_;  // harmonics of F / Omega^2
};

}  // namespace flexcrank::hb
