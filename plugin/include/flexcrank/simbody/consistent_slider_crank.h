#pragma once
/// @file
/// The slider-crank with the flexible rod's exact consistent mass matrix
/// inside Simbody, in mass-orthonormal coordinates:
///
/// Over the free nodal dofs q (all but u_1, v_1; also but u_B, v_B when
/// pinned) the rod's mass matrix is factored once, M = R R^T (Cholesky).
/// The coordinates p = R^T q (q = B p, B = R^{-T}) ride on unit-mass Slider mobilizers ("carriers")
/// hanging from Ground, so Simbody's mass matrix for them is exactly the
/// identity and Simbody adds no inertia of its own to them. A Force::Custom
/// applies B^T Q (with every matrix projected once: B^T K B p, ...) for
///   Q = F(t) - (2 phi_t S + Cd) q' - (K + K_G(t) - phi_t^2 M_t + phi_tt S) q
/// (elastic, geometric stiffness, Rayleigh, and every inertia term of the
/// prescribed reference motion: docs/model.md); the rod-end conditions are a
/// custom constraint on the carriers, perr = v_B cos(phi) - u_B sin(phi) with
/// u_B, v_B linear in p. The crank and the rod frame are present with their
/// prescribed motions (as in NodeBodySliderCrank); they carry no mass. The
/// slider mass, when given, is a Simbody body (SliderCrankSystem) and is left
/// out of M, M_t, S and the load vectors here.
///
/// Accepts a consistent or a lumped PeriodicModel (the lumped one must match
/// the node-body model), full or modally reduced: for a reduced model the
/// carriers carry the model's Craig-Bampton coordinates plus v_B (whose
/// constraint is the same), mass-orthonormalised, so Simbody integrates
/// exactly the reduced equations hb solves (docs/model.md "Modal
/// reduction"). Quasi-static shapes (docs/model.md "Quasi-static shapes")
/// are not carriers but z states of the force: they have no inertia, and
/// their rates solve their rows of the equations, (2 phi_t S + Cd)_bb b' = ...,
/// at every evaluation.

#include <vector>

#include "flexcrank/fe/rod_mesh.h"
#include "flexcrank/simbody/slider_crank_system.h"

namespace flexcrank::simbody {

class ConsistentSliderCrank : public SliderCrankSystem {
 public:
  /// @throws std::invalid_argument for Omega <= 0.
  ConsistentSliderCrank(const mechanism::PeriodicModel& model, double Omega);
  /// It keeps a reference to the model: a temporary would dangle.
  ConsistentSliderCrank(const mechanism::PeriodicModel&& model, double Omega) = delete;

  const char* representation() const override;
  void nodal_state(const SimTK::State& s, Eigen::VectorXd& q, Eigen::VectorXd& qd,
                   Eigen::VectorXd* qdd = nullptr) const override;
  double kinetic_energy(const SimTK::State& s) const override;

 private:
  class CarrierForce;
  /// basis_, quasi_static_ and project_; returns G = [B, T_s].
  Eigen::MatrixXd build_carrier_basis(const mechanism::PeriodicModel& model);
  void add_carriers(const mechanism::PeriodicModel& model, double Omega);
  void set_nodal_state(SimTK::State& s, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const override;
  void rod_inertia_resultants(const SimTK::State& s, Eigen::Vector2d& F, double& H_A) const override;
  /// Full q plus the rigid positions (u_i = s_i), and the rigid rotation
  /// mode (v_i = s_i, psi_i = 1), for the resultants.
  Eigen::VectorXd with_rigid_positions(const Eigen::VectorXd& q) const;

  fe::RodMatrices rod_;  ///< the rod's own matrices, without the slider mass
  std::vector<SimTK::MobilizedBodyIndex> carriers_;
  std::vector<int> free_;                ///< full-space index of each free dof (carrier order)
  Eigen::MatrixXd basis_;                ///< B: q_free = B p (+ T_s b), B^T M B = I
  Eigen::MatrixXd quasi_static_;         ///< T_s: the quasi-static shapes over the free dofs
  Eigen::MatrixXd project_;              ///< (p, b) = project_ q_free
  const CarrierForce* force_ = nullptr;  ///< owned by the force subsystem
  double rotary_ = 0;                    ///< int rhoI ds (f_psi on the rigid rotation)
};

}  // namespace flexcrank::simbody
