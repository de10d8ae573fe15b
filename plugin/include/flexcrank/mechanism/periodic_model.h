#pragma once
/// @file
/// The reduced periodic system of the flexible slider-crank,
/// M(t) x'' + C(t) x' + K(t) x = F(t), in the independent dofs x
/// (docs/model.md, with its derivation).
///
/// Every coefficient is a sum of constant matrices times scalar functions of
/// the crank angle, each scalar a monomial in the kinematic quantities
/// (tan(phi) and its derivatives, phi', phi'', the acceleration of A and the
/// slider's force on the rod) times a power of Omega:
///   M(t) = sum_m  c_m(theta) Omega^{p_m} B_m.
/// All those kinematic quantities vanish at lambda = 0, so the `linear`
/// variant (value plus lambda d/dlambda at lambda = 0 of every entry) keeps
/// the constant terms, replaces the degree-1 monomials by their first-order
/// parts and drops the rest. Harmonic balance Fourier-transforms only the
/// scalars, once per sweep.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flexcrank/fe/rod_mesh.h"
#include "flexcrank/mechanism/linear_periodic_system.h"
#include "flexcrank/mechanism/slider_crank_kinematics.h"

namespace flexcrank::mechanism {

/// How the rigid motion enters the deformation equations (docs/model.md).
enum class Kinematics { exact, linear };
const char* to_string(Kinematics k);

/// Options of the reduced model; defaults as in the defaults table of docs/model.md.
struct PeriodicModelOptions {
  fe::MassModel mass = fe::MassModel::consistent;
  fe::BoundaryCondition bc = fe::BoundaryCondition::slider;
  bool geometric_stiffness = false;
  double rayleigh_alpha = 0;  ///< [1/s], >= 0
  double rayleigh_beta = 0;   ///< [s], >= 0
  double slider_mass = 0;     ///< M4 [kg], >= 0
  /// Modal reduction (Craig-Bampton, docs/model.md "Modal reduction"): keep
  /// this many fixed-interface modes of the rod (u_{n+1} = 0, i.e. pinned),
  /// plus, for the slider end, the static constraint mode of u_{n+1}.
  /// 0: no reduction. At most interior_dofs().
  int modes = 0;
  /// Quasi-static shapes (docs/model.md "Quasi-static shapes"), with modal
  /// reduction: of the reduced basis' interior part (u_{n+1} = 0), the Ritz
  /// vectors at rest above this frequency [rad/s] lose their inertia (every
  /// mass term in their rows and columns, and the moving end's inertia terms
  /// in their rows): they follow damping and stiffness, a first-order
  /// equation at the rate of the damping, instead of oscillating or relaxing
  /// at beta w^2. 0: none. Needs Rayleigh damping (alpha or beta > 0).
  double quasi_static_above = 0;
};

/// Number of independent dofs other than the slider-end dof u_{n+1}: the
/// most fixed-interface modes a mesh has.
int interior_dofs(const fe::RodMesh& mesh, fe::BoundaryCondition bc);

/// The kinematic quantities that the coefficient monomials are made of
/// (derivatives with respect to theta, i.e. Omega = 1).
enum KinematicScalar : int {
  kTau = 0,  ///< tan(phi)
  kTau1,     ///< d tan(phi) / d theta
  kTau2,     ///< d^2 tan(phi) / d theta^2
  kPhi1,     ///< d phi / d theta
  kPhi2,     ///< d^2 phi / d theta^2
  kAi,       ///< a_A . e_i / Omega^2 [m]
  kAj,       ///< a_A . e_j / Omega^2 [m]
  kRBi,      ///< slider's force on the rod along e_i / Omega^2 [N s^2]
  kKinematicScalarCount
};
using KinematicScalars = std::array<double, kKinematicScalarCount>;

/// prefactor * prod(kinematic scalars in factors) * Omega^omega_power.
struct Coefficient {
  double prefactor = 1;
  std::vector<int> factors;  ///< KinematicScalar indices (repeats allowed)
  int omega_power = 0;
  /// Value of prefactor * prod(factors) (without the Omega power) for the
  /// given scalars; `linear` keeps degree <= 1 only (see file comment).
  double value(const KinematicScalars& s, Kinematics k) const;
};
struct MatrixTerm {
  Coefficient c;
  Eigen::MatrixXd B;
  /// Built from the rod's mass matrix acting on accelerations (M q'' with
  /// q = T(t) x): the terms a quasi-static shape's rows drop.
  bool inertia = false;
};
struct VectorTerm {
  Coefficient c;
  Eigen::VectorXd b;
};

class PeriodicModel {
 public:
  /// @throws std::invalid_argument for negative damping or slider mass, or if
  /// the kinematics' rod length differs from the mesh's.
  PeriodicModel(const fe::RodMesh& mesh, const SliderCrankKinematics& kinematics, const PeriodicModelOptions& options);

  /// Number of coordinates y the coefficients act on: the independent dofs
  /// x, or with modal reduction the kept modes (plus the slider-end mode),
  /// x = basis() y.
  int size() const { return size_; }
  /// The independent dofs x (what solutions are reported in).
  const fe::DofMap& dofs() const { return dofs_; }
  bool reduced() const { return options_.modes > 0; }
  /// Number of quasi-static coordinates: the last ones of y (0 without
  /// options().quasi_static_above). Their mass rows and columns are zero.
  int quasi_static() const { return quasi_static_; }
  /// x = basis() y (dofs().size() x size()); empty without reduction.
  const Eigen::MatrixXd& basis() const { return basis_; }
  /// Rows of coordinates y (one column per coordinate) as rows of dofs x.
  Eigen::MatrixXd to_dofs(const Eigen::MatrixXd& y_rows) const;
  /// The coordinates y of dofs x (least squares: exact for x in the span).
  Eigen::VectorXd to_coordinates(const Eigen::VectorXd& x) const;
  const fe::RodMesh& mesh() const { return mesh_; }
  const SliderCrankKinematics& kinematics() const { return kin_; }
  const PeriodicModelOptions& options() const { return options_; }
  /// Full-space matrices the model was built from.
  const fe::RodMatrices& rod() const { return rod_; }
  /// Rayleigh damping alpha M + beta K over all nodal dofs (M with the slider).
  const Eigen::MatrixXd& rayleigh_damping() const { return Cd_; }

  const std::vector<MatrixTerm>& mass_terms() const { return mass_; }
  const std::vector<MatrixTerm>& damping_terms() const { return damping_; }
  const std::vector<MatrixTerm>& stiffness_terms() const { return stiffness_; }
  const std::vector<VectorTerm>& force_terms() const { return force_; }

  /// Kinematic scalars at crank angle theta: exact values, or their
  /// first-order parts for `linear`.
  KinematicScalars scalars(double theta, Kinematics k) const;

  /// The coefficients at time t for crank speed Omega [rad/s].
  void evaluate(double t, double Omega, Kinematics k, Eigen::MatrixXd& M, Eigen::MatrixXd& C, Eigen::MatrixXd& K,
                Eigen::VectorXd& F) const;

  /// The rigid rod's axial force N(s) = n[0] + n[1] s + n[2] s^2 [N] (tension
  /// > 0; docs/model.md "Geometric stiffness") at time t for crank speed Omega, so
  /// that K_G(t) = sum_k n[k] rod().G[k] over the full nodal dofs. The same
  /// polynomial the stiffness terms are built from.
  std::array<double, 3> axial_force(double t, double Omega, Kinematics k) const;

  /// Natural frequencies at rest (Omega = 0, theta = 0) [rad/s], ascending,
  /// with the mode shapes (columns over dofs x, mass-normalised) if wanted.
  /// Of the reduced model when reduced; with quasi-static shapes, of the
  /// coordinates that keep their inertia, the quasi-static ones held at 0.
  Eigen::VectorXd natural_frequencies(Eigen::MatrixXd* shapes = nullptr) const;

  /// Eigenvalues [1/s] of the first-order system y' = A y, y = (x, x'),
  /// with the coefficients frozen at time t (the linearised system an
  /// explicit integrator sees over one step). With quasi-static shapes the
  /// state is (x_d, x_d', x_s): their rates follow from C_ss x_s' = ....
  Eigen::VectorXcd frozen_eigenvalues(double t, double Omega, Kinematics k) const;

  /// Largest fixed step [s] for which explicit Euler is stable on the
  /// frozen system at time t: min over eigenvalues with Re < 0 of
  /// -2 Re(l) / |l|^2 (|1 + h l| <= 1).
  double explicit_euler_step_limit(double t, double Omega, Kinematics k) const;

  /// Index of the node nearest L/2 (0-based; the lower one on a tie).
  int mid_node() const { return mesh_.elements() / 2; }

 private:
  void check_options() const;
  void add_matrix_terms();                 // mass_, damping_, stiffness_ in the dofs
  void add_force_terms();                  // force_ in the dofs
  void reduce_to_modes();                  // basis_, and every term projected on it
  void project(const Eigen::MatrixXd& T);  // every term B -> T' B T, b -> T' b
  void make_quasi_static(double cut);
  fe::RodMesh mesh_;
  SliderCrankKinematics kin_;
  PeriodicModelOptions options_;
  fe::DofMap dofs_;
  fe::RodMatrices rod_;
  Eigen::MatrixXd Cd_;
  int size_ = 0;
  int quasi_static_ = 0;
  Eigen::MatrixXd basis_;
  std::vector<MatrixTerm> mass_, damping_, stiffness_;
  std::vector<VectorTerm> force_;
};

/// What a mode of the rod mostly is.
enum class ModeKind { axial, bending };
const char* to_string(ModeKind k);
/// Axial if more than half of the mode's kinetic energy q^T M q (q the full
/// nodal vector of the mode shape phi, phi over model.dofs()) lies in the
/// axial dofs u_i; bending otherwise.
ModeKind classify_mode(const PeriodicModel& model, const Eigen::VectorXd& phi);

/// A PeriodicModel at one crank speed and kinematics variant, as a
/// LinearPeriodicSystem for time integrators and Floquet analysis.
class PeriodicModelAtSpeed : public LinearPeriodicSystem {
 public:
  /// @param Omega crank speed [rad/s], > 0.
  PeriodicModelAtSpeed(const PeriodicModel& model, double Omega, Kinematics k);
  /// It keeps a reference to the model: a temporary would dangle.
  PeriodicModelAtSpeed(const PeriodicModel&& model, double Omega, Kinematics k) = delete;
  int size() const override { return model_.size(); }
  double period() const override;
  void evaluate(double t, Eigen::MatrixXd& M, Eigen::MatrixXd& C, Eigen::MatrixXd& K,
                Eigen::VectorXd& F) const override;
  /// The homogeneous part only (F is set to zero): for Floquet analysis.
  PeriodicModelAtSpeed homogeneous() const;

 private:
  const PeriodicModel& model_;
  double Omega_;
  Kinematics k_;
  bool homogeneous_ = false;
};

}  // namespace flexcrank::mechanism
