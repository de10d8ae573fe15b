#pragma once
/// @file
/// A planar Timoshenko beam of node bodies for any Simbody system, in a
/// corotational formulation.
///
/// Every node is a Simbody body carrying its share of the beam's mass and
/// rotary inertia, so Simbody computes every inertia coupling both ways.
/// Node 0 hangs from a body of the caller's system (a Pin or a Weld at a
/// station); the other nodes are free planar bodies (Planar mobilizers on
/// Ground). Coordinates: node 0's one q is its angle relative to the base's
/// mobilizer frame (the base frame turned by `angle`; none when welded);
/// node i > 0 has Simbody's Planar order q = (angle, x, y) in Ground, u = q'
/// (angular velocity, vx, vy), except a last node kept on a line of Ground
/// (TipLine): q = (line angle - angle, -s) at the line's point + s along
/// it, u = q'. The node states below (NodeState,
/// fe::PlanarNode, set_node_state) are in Ground whatever the node. Attach the last
/// node with ordinary Simbody constraints (attach_end: a pin to a body is
/// two PointInPlane; a point on a line, one).
///
/// The element math is on plain numbers in fe/corotational_element.h: the
/// corotational natural deformations and forces, and the two elements
/// (fe::CorotationalElementKind): the 3-node element with Gauss-Lobatto
/// (Simpson) node masses, the default, whose inertia load converges like
/// l^4, and the 2-node element with lumped masses (like l^2). A rigid motion
/// leaves the deformations at zero exactly, whatever the rotation; the
/// element is linear in them, so large rotations carry small strains
/// correctly, and the stiffening of an axial force emerges from the chord
/// rotation (what the prescribed-frame model adds as its geometric
/// stiffness). This class gathers the node bodies' states, calls the
/// element math and scatters the node loads onto the bodies.

#include <optional>
#include <vector>

#include <Simbody.h>

#include "flexcrank/fe/beam_section.h"
#include "flexcrank/fe/corotational_element.h"

namespace flexcrank::simbody {

/// How node 0 hangs from its base: pinned (turning about +z, or about -z:
/// the same pin, its coordinate counted the other way), welded, or on a
/// slider (the node keeps the base's orientation and moves along a line).
enum class BeamAttachment { pin, pin_about_minus_z, weld, slider };
/// How the last node attaches (attach_end): pinned to a body's station,
/// welded to it (the pin plus a constant angle), or kept on a line of the
/// body through the station (a slider end: the node slides and turns).
enum class EndAttachment { pin, weld, point_on_line };

/// A line fixed in Ground that the beam's last node stays on (a slider
/// end): through `point`, along the direction `angle` [rad] about Z.
struct TipLine {
  SimTK::Vec3 point{0};
  double angle = 0;
};

class CorotationalBeam {
 public:
  /// Per element: axial force N (tension > 0) [N], shear force
  /// Q = -(M_a + M_b) / ell [N] and the end moments M_a, M_b acting on the
  /// element [N m], from the natural forces.
  struct Resultants {
    double N, Q, M_a, M_b;
  };

  /// A straight beam of length L [m] and `elements` equal elements of the
  /// given kind (elements + 1 nodes for the 2-node element, 2 elements + 1
  /// for the 3-node one). Node 0 is attached to `base` at `station` (base
  /// frame) by `attachment`, the beam pointing along the base frame's
  /// direction `angle` [rad] about Z. rayleigh_beta [s] >= 0 damps the
  /// natural deformation rates; rayleigh_alpha [1/s] >= 0 the node
  /// velocities relative to the beam's rigid frame, in proportion to the
  /// node masses (fe::mass_damping_loads: the root node's frame for a weld,
  /// else the chord from node 0 to the last node). A slider's line is
  /// turned by slider_angle [rad] about Z from the beam's direction. With
  /// tip_line the last node is mobilized on that line of Ground (two
  /// coordinates: it slides and turns) instead of a free Planar body: the
  /// slider end with no constraint, so that Simbody's forward dynamics has
  /// no multiplier to solve for (a realization through Acceleration costs
  /// a third of the one with attach_end's constraint at four elements).
  /// @throws std::invalid_argument for bad sizes or values.
  CorotationalBeam(SimTK::SimbodyMatterSubsystem& matter, SimTK::GeneralForceSubsystem& forces,
                   const fe::BeamSection& section, double L, int elements, const SimTK::MobilizedBody& base,
                   const SimTK::Vec3& station, BeamAttachment attachment, double angle, double rayleigh_beta = 0,
                   fe::CorotationalElementKind element = fe::CorotationalElementKind::three_node_lobatto,
                   double slider_angle = 0, double rayleigh_alpha = 0,
                   const std::optional<TipLine>& tip_line = std::nullopt);

  /// Attaches the last node to `body` at `station` (body frame) with
  /// ordinary Simbody constraints (PointInPlane, ConstantAngle).
  /// `direction` (body frame, in the XY plane): for point_on_line the
  /// line's direction; for weld the direction the node's tangent (x axis)
  /// keeps; unused for pin. Call before realizing the topology. Returns
  /// the number of constraints (1 to 3).
  int attach_end(SimTK::MobilizedBody& body, const SimTK::Vec3& station, EndAttachment kind,
                 const SimTK::UnitVec3& direction = SimTK::UnitVec3(1, 0, 0));

  /// A node's planar state in Ground: position (x, y) [m], tangent angle
  /// [rad] (the body's x axis), and their rates (s through Velocity).
  struct NodeState {
    SimTK::Vec2 position, velocity;
    double angle, angular_velocity;
  };
  NodeState node_state(const SimTK::State& s, int i) const;
  /// Every node's state on plain numbers (s through Velocity; rates zero
  /// unless `with_rates`).
  std::vector<fe::PlanarNode> planar_nodes(const SimTK::State& s, bool with_rates = true) const;
  /// Sets node i's coordinates and speeds from its state in Ground (then
  /// realizes s through Velocity). Node 0 follows its base: only its angle
  /// and angular velocity are taken (relative to the base's mobilizer
  /// frame), nothing when welded. Call after setting the base's state.
  void set_node_state(SimTK::State& s, int i, const fe::PlanarNode& p) const;

  int nodes() const { return static_cast<int>(nodes_.size()); }
  double length() const { return layout_.length; }
  /// Elements, node stations and masses, sub-element length.
  const fe::CorotationalLayout& layout() const { return layout_; }
  double rayleigh_alpha() const { return alpha_; }
  fe::CorotationalElementKind element_kind() const { return layout_.kind; }
  const SimTK::MobilizedBody& node(int i) const;
  const SimTK::MobilizedBody& last_node() const { return node(nodes() - 1); }
  /// The deflection at arc length `at` [m] from node 0 relative to the chord
  /// through the first and the last node (fe::deflection_from_chord; s
  /// through Position).
  double deflection_from_chord(const SimTK::State& s, double at) const;
  /// The force element (the beam's elastic and damping forces).
  const SimTK::Force& force() const;

  /// Places nodes 1..n undeformed along node 0's tangent, moving rigidly
  /// with node 0 (positions and velocities); realizes s through Velocity.
  /// Call after setting the base's and node 0's coordinates.
  void set_rigid(SimTK::State& s) const;
  /// Strain energy 1/2 sum d^T K_n d [J] (s realized through Position).
  double strain_energy(const SimTK::State& s) const;
  /// Natural deformations (ell - l, psi_a, psi_b) of sub-element e (node e
  /// to node e + 1).
  SimTK::Vec3 deformation(const SimTK::State& s, int e) const;
  /// Stress resultants of every sub-element (s through Velocity: beta's
  /// damping included; alpha's acts on the nodes like an outside load, not
  /// in the sections).
  std::vector<Resultants> resultants(const SimTK::State& s) const;
  /// The beam's force on node i, (torque, force) in Ground (s through
  /// Velocity; elastic and both dampings).
  SimTK::SpatialVec node_force(const SimTK::State& s, int i) const;
  /// Power dissipated by the damping, beta sum dd^T K_n dd + alpha w^T M w
  /// >= 0 [W] (s through Velocity).
  double dissipation_rate(const SimTK::State& s) const;

 private:
  SimTK::SimbodyMatterSubsystem& matter_;
  SimTK::GeneralForceSubsystem& forces_;
  fe::CorotationalLayout layout_;
  fe::CorotationalElement sub_;
  double alpha_;
  fe::DampingFrame frame_;
  std::vector<SimTK::MobilizedBodyIndex> nodes_;
  SimTK::ForceIndex force_;
  const SimTK::Force::Custom::Implementation* beam_force_ = nullptr;  // force_'s, owned by it
};

/// The largest stress and strain over a beam's elements from their
/// resultants: |N| / A + max(|M_a|, |M_b|) c / I at the fibre c = h / 2 of
/// the rectangle h = sqrt(12 I / A) (the same over E for the strain).
struct PeakStress {
  double stress = 0, strain = 0;
  int element = 0;  ///< 1-based, of the largest stress
};
PeakStress peak_stress(const fe::BeamSection& section, const std::vector<CorotationalBeam::Resultants>& r);

}  // namespace flexcrank::simbody
