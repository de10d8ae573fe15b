#pragma once
/// @file
/// The slider-crank with the flexible rod as a Simbody MultibodySystem, in the
/// lumped node-body representation: every FE node is a Simbody body
/// with the lumped mass rhoA l/2 and rotary inertia rhoI l/2 on a Planar
/// mobilizer (rotation psi, then u, v) in the rod's rigid reference frame, so
/// Simbody computes every moving-frame inertia term itself; only the elastic,
/// geometric-stiffness and Rayleigh forces are applied, as mobility forces.
///
///   Ground -Pin(Motion::Steady Omega)-> crank -Pin(A, prescribed -phi - theta)-> rod frame
///   rod frame -Pin-> node 1 (psi_1) ; -Planar-> nodes 2..n
///   node n+1: -Pin-> (pinned end) or -Planar-> plus the slider-end constraint
///   Ground -Slider(X)-> slider body (only when M4 > 0), coupled to node n+1
///
/// The slider end is a custom time-dependent Constraint (docs/model.md):
///   perr = v_B cos(phi(t)) - u_B sin(phi(t)) = 0
/// with exact pverr, paerr (explicit time derivatives included), or, for the
/// cross-check, Simbody's built-in PointInPlane (B's origin on Ground's y = 0).

#include <utility>
#include <vector>

#include "flexcrank/simbody/slider_crank_system.h"

namespace flexcrank::simbody {

class NodeBodySliderCrank : public SliderCrankSystem {
 public:
  /// @param model a PeriodicModel with lumped mass; either end, any slider
  /// mass, geometric stiffness on or off. @param Omega crank speed [rad/s], > 0.
  /// @param constraint point_in_plane only without a slider body.
  /// @throws std::invalid_argument otherwise.
  NodeBodySliderCrank(const mechanism::PeriodicModel& model, double Omega,
                      SliderEndConstraint constraint = SliderEndConstraint::custom);
  /// It keeps a reference to the model: a temporary would dangle.
  NodeBodySliderCrank(const mechanism::PeriodicModel&& model, double Omega,
                      SliderEndConstraint constraint = SliderEndConstraint::custom) = delete;
  /// The same bodies, constraints and rod force added to a caller's system
  /// (examples/flexible_rod_in_your_system.cpp): add your own bodies and
  /// forces, realize the topology, start from rest_state(). Its node and
  /// slider bodies are physical, so Simbody's gravity, springs and contacts
  /// on them act as on any body.
  NodeBodySliderCrank(SimTK::MultibodySystem& system, SimTK::SimbodyMatterSubsystem& matter,
                      SimTK::GeneralForceSubsystem& forces, const mechanism::PeriodicModel& model, double Omega,
                      SliderEndConstraint constraint = SliderEndConstraint::custom);
  NodeBodySliderCrank(SimTK::MultibodySystem& system, SimTK::SimbodyMatterSubsystem& matter,
                      SimTK::GeneralForceSubsystem& forces, const mechanism::PeriodicModel&& model, double Omega,
                      SliderEndConstraint constraint = SliderEndConstraint::custom) = delete;

  const char* representation() const override { return "node-body (lumped masses as Simbody bodies)"; }
  void nodal_state(const SimTK::State& s, Eigen::VectorXd& q, Eigen::VectorXd& qd,
                   Eigen::VectorXd* qdd = nullptr) const override;
  double kinetic_energy(const SimTK::State& s) const override;
  /// Position (x, y) in Ground of node i (0-based) [m], as Simbody computes it.
  Eigen::Vector2d node_position(const SimTK::State& s, int i) const;
  /// Node i's body (0-based, A to B).
  const SimTK::MobilizedBody& node(int i) const;

  /// A nodal dof carried by a mobilizer coordinate.
  struct Slot {
    SimTK::MobilizedBodyIndex mobod;
    int which;  ///< q index in the mobilizer (u = qdot for Pin and Planar)
    int full;   ///< full-space dof index
  };

 private:
  void build(SliderEndConstraint constraint);
  void set_nodal_state(SimTK::State& s, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const override;
  void rod_inertia_resultants(const SimTK::State& s, Eigen::Vector2d& F, double& H_A) const override;

  std::vector<Slot> slots_;
  std::vector<SimTK::MobilizedBodyIndex> nodes_;
};

}  // namespace flexcrank::simbody
