#pragma once
/// @file
/// The slider-crank with the flexible rod as a Simbody MultibodySystem, in the
/// lumped node-body representation (issue 3, first part): every FE node is a
/// Simbody body with the lumped mass rhoA l/2 and rotary inertia rhoI l/2 on
/// a Planar mobilizer (rotation psi, then u, v) in the rod's rigid reference
/// frame, so Simbody computes every moving-frame inertia term itself; only
/// the elastic and Rayleigh forces are applied, as mobility forces.
///
///   Ground -Pin(Motion::Steady Omega)-> crank -Pin(A, prescribed -phi - theta)-> rod frame
///   rod frame -Pin-> node 1 (psi_1) ; -Planar-> nodes 2..n ; -Pin-> node n+1 (pinned end)
///
/// Not yet here: the slider end (custom time-dependent constraint), the
/// consistent-mass representation, slider mass, geometric stiffness.

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Simbody.h>

#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::simbody {

class NodeBodySliderCrank {
 public:
  /// @param model a PeriodicModel with lumped mass, pinned end, no slider mass
  /// and no geometric stiffness (what this representation supports so far).
  /// @param Omega crank speed [rad/s], > 0.
  /// @throws std::invalid_argument otherwise.
  NodeBodySliderCrank(const mechanism::PeriodicModel& model, double Omega);
  ~NodeBodySliderCrank();
  NodeBodySliderCrank(const NodeBodySliderCrank&) = delete;
  NodeBodySliderCrank& operator=(const NodeBodySliderCrank&) = delete;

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
  /// For each independent dof: its mobilizer and which of its q's.
  std::vector<std::pair<SimTK::MobilizedBodyIndex, int>> dof_q_;
  SimTK::State initial_;
};

}  // namespace flexcrank::simbody
