#pragma once
/// @file
/// A planar Timoshenko beam of node bodies for any Simbody system, in a
/// corotational formulation.
///
/// Every node is a Simbody body with the lumped mass rhoA l / 2 per adjacent
/// element and rotary inertia rhoI l / 2, so Simbody computes every inertia
/// coupling both ways. Node 0 hangs from a body of the caller's system (a Pin
/// or a Weld at a station); the other nodes are free planar bodies (Planar
/// mobilizers on Ground: x, y, angle). Attach the last node with ordinary
/// Simbody constraints (a pin to a body: two PointInPlane; a point on a
/// line: one PointInPlane).
///
/// Each element's frame follows its two end nodes: the chord from node a to
/// node b, length ell at angle beta. Its natural deformations are the
/// stretch ell - l and the section rotations relative to the chord,
/// psi_a = theta_a - beta, psi_b = theta_b - beta (node body angles
/// theta, whose x axes are the beam's tangent in the undeformed state).
/// The natural forces (N, M_a, M_b) = K_n (ell - l, psi_a, psi_b) + beta_R
/// K_n d/dt(...) with K_n the Timoshenko element stiffness on (u_2, psi_1,
/// psi_2) (fe::TimoshenkoElement), and the node forces are the exact
/// gradient of the strain energy 1/2 d^T K_n d:
///   node a: N e - (M_a + M_b) / ell n,  torque M_a  (applied: the negative)
///   node b: -N e + (M_a + M_b) / ell n, torque M_b
/// with e, n the chord's unit tangent and normal. A rigid motion leaves d at
/// zero exactly, whatever the rotation; the element is linear in d, so large
/// rotations carry small strains correctly, and the stiffening of an axial
/// force emerges from the chord rotation (what the prescribed-frame model
/// adds as its geometric stiffness).

#include <vector>

#include <Simbody.h>

#include "flexcrank/fe/beam_section.h"

namespace flexcrank::simbody {

enum class BeamAttachment { pin, weld };
/// How the last node attaches (attach_end): pinned to a body's station,
/// welded to it (the pin plus a constant angle), or kept on a line of the
/// body through the station (a slider end: the node slides and turns).
enum class EndAttachment { pin, weld, point_on_line };

class CorotationalBeam {
 public:
  /// Per element: axial force N (tension > 0) [N], shear force
  /// Q = -(M_a + M_b) / ell [N] and the end moments M_a, M_b acting on the
  /// element [N m], from the natural forces.
  struct Resultants {
    double N, Q, M_a, M_b;
  };

  /// A straight beam of length L [m] and `elements` equal elements.
  /// Node 0 is attached to `base` at `station` (base frame) by `attachment`,
  /// the beam pointing along the base frame's direction `angle` [rad] about
  /// Z. rayleigh_beta [s] >= 0 damps the natural deformation rates.
  /// @throws std::invalid_argument for bad sizes or values.
  CorotationalBeam(SimTK::SimbodyMatterSubsystem& matter, SimTK::GeneralForceSubsystem& forces,
                   const fe::BeamSection& section, double L, int elements, const SimTK::MobilizedBody& base,
                   const SimTK::Vec3& station, BeamAttachment attachment, double angle, double rayleigh_beta = 0);

  /// Attaches the last node to `body` at `station` (body frame) with
  /// ordinary Simbody constraints (PointInPlane, ConstantAngle).
  /// `direction` (body frame, in the XY plane): for point_on_line the
  /// line's direction; for weld the direction the node's tangent (x axis)
  /// keeps; unused for pin. Call before realizing the topology. Returns
  /// the number of constraints (1 to 3).
  int attach_end(SimTK::MobilizedBody& body, const SimTK::Vec3& station, EndAttachment kind,
                 const SimTK::UnitVec3& direction = SimTK::UnitVec3(1, 0, 0));

  /// A node's planar state in Ground: position [m], tangent angle [rad]
  /// (the body's x axis), and their rates (s through Velocity).
  struct NodeState {
    SimTK::Vec2 position, velocity;
    double angle, angular_velocity;
  };
  NodeState node_state(const SimTK::State& s, int i) const;

  int nodes() const { return static_cast<int>(nodes_.size()); }
  double length() const { return L_; }
  const SimTK::MobilizedBody& node(int i) const;
  /// The force element (the beam's elastic and damping forces).
  const SimTK::Force& force() const;

  /// Places nodes 1..n undeformed along node 0's tangent, moving rigidly
  /// with node 0 (positions and velocities); realizes s through Velocity.
  /// Call after setting the base's and node 0's coordinates.
  void set_rigid(SimTK::State& s) const;
  /// Strain energy 1/2 sum d^T K_n d [J] (s realized through Position).
  double strain_energy(const SimTK::State& s) const;
  /// Natural deformations (ell - l, psi_a, psi_b) of element e.
  SimTK::Vec3 deformation(const SimTK::State& s, int e) const;
  /// Stress resultants of every element (s through Velocity: damping included).
  std::vector<Resultants> resultants(const SimTK::State& s) const;
  /// The beam's force on node i, (torque, force) in Ground (s through
  /// Velocity; elastic and damping).
  SimTK::SpatialVec node_force(const SimTK::State& s, int i) const;
  /// Power dissipated by the damping, beta sum dd^T K_n dd >= 0 [W]
  /// (s through Velocity).
  double dissipation_rate(const SimTK::State& s) const;

 private:
  SimTK::SimbodyMatterSubsystem& matter_;
  SimTK::GeneralForceSubsystem& forces_;
  double L_;
  std::vector<SimTK::MobilizedBodyIndex> nodes_;
  SimTK::ForceIndex force_;
  SimTK::Mat33 Kn_;
  double beta_;
};

}  // namespace flexcrank::simbody
