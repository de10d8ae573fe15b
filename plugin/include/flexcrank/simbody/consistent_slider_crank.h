#pragma once
/// @file
/// The slider-crank with the flexible rod's exact consistent mass matrix
/// inside Simbody, in mass-orthonormal coordinates (issue 3):
///
/// Over the free nodal dofs q (all but u_1, v_1; also but u_B, v_B when
/// pinned) the rod's mass matrix is factored once, M = R R^T (Cholesky).
/// The coordinates p = R^T q ride on unit-mass Slider mobilizers ("carriers")
/// hanging from Ground, so Simbody's mass matrix for them is exactly the
/// identity and Simbody adds no inertia of its own to them. A Force::Custom
/// computes q = R^{-T} p, q' = R^{-T} p' and applies R^{-1} Q with
///   Q = F(t) - (2 phi_t S + Cd) q' - (K - phi_t^2 M_t + phi_tt S) q
/// (elastic, Rayleigh, and every inertia term of the prescribed reference
/// motion: docs/model.md); the slider-end condition is a custom constraint on
/// the carriers, perr = v_B cos(phi) - u_B sin(phi) with u_B, v_B linear in p.
/// The crank and the rod frame are present with their prescribed motions
/// (as in NodeBodySliderCrank); they carry no mass.
///
/// Accepts a consistent or a lumped PeriodicModel (the lumped one must match
/// the node-body model). Not yet: slider mass, geometric stiffness.

#include <vector>

#include <Eigen/Core>
#include <Simbody.h>

#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::simbody {

class ConsistentSliderCrank {
 public:
  /// @throws std::invalid_argument for a slider mass, geometric stiffness, or
  /// Omega <= 0.
  ConsistentSliderCrank(const mechanism::PeriodicModel& model, double Omega);
  ConsistentSliderCrank(const ConsistentSliderCrank&) = delete;
  ConsistentSliderCrank& operator=(const ConsistentSliderCrank&) = delete;

  SimTK::MultibodySystem& system() { return system_; }
  const SimTK::MultibodySystem& system() const { return system_; }
  /// Initial state: rigid motion at theta = 0, rest deformation, realized.
  const SimTK::State& initial_state() const { return initial_; }
  /// The independent deformation dofs in the order of model.dofs().
  Eigen::VectorXd independent_dofs(const SimTK::State& s) const;
  double period() const { return 2 * SimTK::Pi / Omega_; }

 private:
  const mechanism::PeriodicModel& model_;
  double Omega_;
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  std::vector<SimTK::MobilizedBodyIndex> carriers_;
  Eigen::MatrixXd Rt_inv_;        ///< R^{-T}: q = R^{-T} p (free dofs)
  std::vector<int> independent_;  ///< position of each independent dof in the free list
  SimTK::State initial_;
};

}  // namespace flexcrank::simbody
