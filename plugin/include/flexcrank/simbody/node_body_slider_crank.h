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
///   rod frame -Pin-> node 1 (psi_1) ; -Planar-> nodes 2..n
///   node n+1: -Pin-> (pinned end) or -Planar-> plus the slider-end constraint
///
/// The slider end is a custom time-dependent Constraint (MODEL.md):
///   perr = v_B cos(phi(t)) - u_B sin(phi(t)) = 0
/// with exact pverr, paerr (explicit time derivatives included), or, for the
/// cross-check, Simbody's built-in PointInPlane (B's origin on Ground's y = 0).
///
/// Not yet here: the consistent-mass representation, slider mass, geometric
/// stiffness.

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Simbody.h>

#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::simbody {

/// perr, pverr, paerr of the slider condition for given end motion and rod
/// angle phi with its time derivatives (the Constraint uses exactly this).
struct SliderEndErrors {
  double perr, pverr, paerr;
};
SliderEndErrors slider_end_errors(double u, double v, double ud, double vd, double udd, double vdd,
                                  double phi, double phi_t, double phi_tt);

/// Which slider-end constraint to build.
enum class SliderEndConstraint { custom, point_in_plane };

class NodeBodySliderCrank {
 public:
  /// @param model a PeriodicModel with lumped mass, no slider mass and no
  /// geometric stiffness (what this representation supports so far); either end.
  /// @param Omega crank speed [rad/s], > 0.
  /// @throws std::invalid_argument otherwise.
  NodeBodySliderCrank(const mechanism::PeriodicModel& model, double Omega,
                      SliderEndConstraint constraint = SliderEndConstraint::custom);
  ~NodeBodySliderCrank();
  NodeBodySliderCrank(const NodeBodySliderCrank&) = delete;
  NodeBodySliderCrank& operator=(const NodeBodySliderCrank&) = delete;

  SimTK::MultibodySystem& system() { return system_; }
  const SimTK::MultibodySystem& system() const { return system_; }
  /// Initial state: rigid motion at theta = 0, rest deformation, realized.
  const SimTK::State& initial_state() const { return initial_; }

  /// The independent deformation dofs in the order of model.dofs().
  Eigen::VectorXd independent_dofs(const SimTK::State& s) const;
  /// Position (x, y) in Ground of node i (0-based) [m], as Simbody computes it.
  Eigen::Vector2d node_position(const SimTK::State& s, int i) const;

  double period() const { return 2 * SimTK::Pi / Omega_; }

 private:
  const mechanism::PeriodicModel& model_;
  double Omega_;
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  /// For each independent dof: its mobilizer and which of its q's.
  std::vector<std::pair<SimTK::MobilizedBodyIndex, int>> dof_q_;
  std::vector<SimTK::MobilizedBodyIndex> nodes_;
  SimTK::State initial_;
};

}  // namespace flexcrank::simbody
