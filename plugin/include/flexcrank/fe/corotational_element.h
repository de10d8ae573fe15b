#pragma once
/// @file
/// The corotational planar Timoshenko beam on plain numbers: node positions,
/// angles and rates in, node forces out. No Simbody here; the Simbody
/// adapter (simbody/corotational_beam.h) gathers the node bodies' states
/// into PlanarNode values and scatters the PlanarLoad values back.
///
/// Each (sub-)element's frame follows its two end nodes: the chord from
/// node a to node b, length ell at angle beta. Its natural deformations are
/// the stretch ell - l and the section rotations relative to the chord,
/// psi_a = theta_a - beta, psi_b = theta_b - beta. The natural forces
/// (N, M_a, M_b) = K_n (d + beta_R d') with K_n the Timoshenko element
/// stiffness on (u_2, psi_1, psi_2) (fe::TimoshenkoElement), and the node
/// loads are the exact negative gradient of the strain energy 1/2 d^T K_n d:
///   node a: force   N e - (M_a + M_b) / ell n,   torque -M_a
///   node b: force -(N e - (M_a + M_b) / ell n),  torque -M_b
/// with e, n the chord's unit tangent and normal (docs/model.md,
/// "The corotational beam").
///
/// Two elements (CorotationalElementKind):
/// - two_node_lumped: one exact Timoshenko element between two nodes, the
///   element's mass rhoA l and rotary inertia rhoI l lumped half at each
///   node (the trapezoidal rule).
/// - three_node_lobatto: nodes at both ends and the midpoint, two exact
///   Timoshenko sub-elements of l / 2 between them, and the masses of the
///   3-point Gauss-Lobatto-Legendre rule (Simpson's): rhoA l (1/6, 4/6, 1/6)
///   and likewise rhoI l. Twice the node bodies of the 2-node element with
///   as many elements; the inertia load it carries converges like l^4
///   instead of l^2 (docs/model.md).

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "flexcrank/fe/beam_section.h"

namespace flexcrank::fe {

/// A node of a planar beam in the plane's fixed frame: position [m], section
/// angle (the tangent of the undeformed beam) [rad], and their rates.
struct PlanarNode {
  double x = 0, y = 0, angle = 0;
  double vx = 0, vy = 0, angular_velocity = 0;
};

/// A planar load on a node: force [N] and torque about Z [N m].
struct PlanarLoad {
  double fx = 0, fy = 0, torque = 0;
};

/// What one (sub-)element is doing.
struct CorotationalEvaluation {
  double ell = 0;             ///< chord length [m]
  double ex = 1, ey = 0;      ///< chord unit tangent (the normal is (-ey, ex))
  Eigen::Vector3d d, d_rate;  ///< (ell - l, psi_a, psi_b) and rates (zero unless asked)
  Eigen::Vector3d natural;    ///< (N, M_a, M_b) = K_n (d + beta_R d_rate) [N, N m, N m]
  PlanarLoad on_a, on_b;      ///< the element's loads on its nodes
};

/// One corotational element of undeformed length l (see the file comment).
class CorotationalElement {
 public:
  /// @throws std::invalid_argument for l or rayleigh_beta not finite, l <= 0
  /// or rayleigh_beta < 0.
  CorotationalElement(const BeamSection& section, double length, double rayleigh_beta = 0);

  double length() const { return l_; }
  double rayleigh_beta() const { return beta_; }
  /// K_n on (ell - l, psi_a, psi_b).
  const Eigen::Matrix3d& natural_stiffness() const { return Kn_; }

  /// Deformations, natural forces and node loads; the rates (and the
  /// damping) only when `with_rates`.
  CorotationalEvaluation evaluate(const PlanarNode& a, const PlanarNode& b, bool with_rates) const;
  /// 1/2 d^T K_n d [J].
  double strain_energy(const PlanarNode& a, const PlanarNode& b) const;
  /// beta_R d'^T K_n d' >= 0 [W].
  double dissipation_rate(const PlanarNode& a, const PlanarNode& b) const;
  /// The same from an evaluation with rates (0 without them).
  double dissipation_rate(const CorotationalEvaluation& e) const;

 private:
  double l_, beta_;
  Eigen::Matrix3d Kn_;
};

enum class CorotationalElementKind { two_node_lumped, three_node_lobatto };

/// "2-node" or "3-node" (the CLI's and the JSON's names).
std::string element_name(CorotationalElementKind kind);
/// "lumped" or "gauss-lobatto": how the element's inertia sits on its nodes.
std::string mass_representation(CorotationalElementKind kind);
/// From element_name(); false for anything else.
bool parse_element_kind(const std::string& name, CorotationalElementKind& kind);

/// A straight beam of `elements` equal elements of one kind: its nodes along
/// the undeformed beam, their masses and rotary inertias, and the
/// sub-elements (node i to node i + 1, all of length sub_length).
struct CorotationalLayout {
  CorotationalElementKind kind = CorotationalElementKind::three_node_lobatto;
  int elements = 0;
  double length = 0;                         ///< L [m]
  double sub_length = 0;                     ///< L / elements or L / (2 elements)
  std::vector<double> station;               ///< arc length of node i from node 0 [m]
  std::vector<double> mass, rotary_inertia;  ///< per node [kg], [kg m^2]
  int nodes() const { return static_cast<int>(station.size()); }
};
/// @throws std::invalid_argument for L not finite or <= 0, or elements
/// outside 1..1000.
CorotationalLayout corotational_layout(const BeamSection& section, double L, int elements,
                                       CorotationalElementKind kind);

/// The rigid frame a beam's mass-proportional damping measures its node
/// velocities against: its chord (node 0 to the last node: the rigid
/// frame of a beam pinned or sliding at its ends), or its root node's frame
/// (a beam welded at node 0).
enum class DampingFrame { chord, root };

/// Rayleigh's mass-proportional damping, alpha M on the deformation rates:
/// with w = (I - P) v the node velocities (vx, vy, angular) relative to the
/// rigid motion P v of `frame` (the chord's: node 0's velocity and the
/// chord's angular velocity n . (v_last - v_0) / |chord|; the root's: node
/// 0's velocity and angular velocity), the loads -alpha (I - P)^T M w
/// (size nodes.size(); M the layout's node masses and rotary inertias).
/// They do no work on any rigid motion (no net force or moment), and
/// dissipate alpha w^T M w (mass_damping_power). alpha [1/s] >= 0.
std::vector<PlanarLoad> mass_damping_loads(const CorotationalLayout& layout, const std::vector<PlanarNode>& nodes,
                                           double alpha, DampingFrame frame);
/// alpha w^T M w >= 0 [W], the power mass_damping_loads dissipate.
double mass_damping_power(const CorotationalLayout& layout, const std::vector<PlanarNode>& nodes, double alpha,
                          DampingFrame frame);

/// The beam's loads on every node (size nodes.size()): the sum of its
/// sub-elements' (node i to i + 1, each `sub`). Rates when `with_rates`.
/// With `dissipation` (and with_rates), the sub-elements' dissipation_rate
/// summed into it from the same evaluations.
std::vector<PlanarLoad> beam_loads(const CorotationalElement& sub, const std::vector<PlanarNode>& nodes,
                                   bool with_rates, double* dissipation = nullptr);

/// The deflection at arc length `at` [m] from node 0, measured from the
/// chord through the first and the last node (positive to its left, i.e.
/// along Z x chord) [m]: the node's own position when one sits at `at`,
/// otherwise the cubic (Euler-Bernoulli Hermite) shape of the sub-element
/// that contains it, from its end positions and section rotations.
double deflection_from_chord(const CorotationalLayout& layout, const std::vector<PlanarNode>& nodes, double at);
/// The centre-line point at arc length `at` (as above: a node's position,
/// or the sub-element's Hermite cubic) [m].
std::array<double, 2> point_at(const CorotationalLayout& layout, const std::vector<PlanarNode>& nodes, double at);

}  // namespace flexcrank::fe
