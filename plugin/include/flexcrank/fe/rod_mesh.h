#pragma once
/// @file
/// A straight rod of n equal Timoshenko elements: assembly of the full-space
/// matrices, boundary conditions and the map to the independent dofs.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "flexcrank/fe/beam_section.h"
#include "flexcrank/fe/timoshenko_element.h"

namespace flexcrank::fe {

/// How the rod's inertia is discretised (docs/model.md "Deformation, energies, elements": mass models).
enum class MassModel { consistent, lumped };
/// End condition at B (docs/model.md "Boundary conditions"). At A always
/// u_1 = v_1 = 0 with psi_1 free.
enum class BoundaryCondition {
  slider,  ///< B on the slider axis: v_{n+1} = u_{n+1} tan(phi(t)), psi free
  pinned   ///< u_{n+1} = v_{n+1} = 0, psi free (simply supported)
};

const char* to_string(MassModel m);
const char* to_string(BoundaryCondition bc);

/// Full-space matrices over the nodal dofs (u_i, v_i, psi_i), node-major,
/// i = 1..n+1 from A (0-based index 3 (i-1) + {0,1,2}). s is the arc length
/// from A. The slider mass, when given, is a point mass at node n+1 and is
/// included in every inertial quantity below.
struct RodMatrices {
  Eigen::MatrixXd K;           ///< elastic stiffness
  Eigen::MatrixXd M;           ///< mass (translational + rotary)
  Eigen::MatrixXd Mt;          ///< translational mass: centrifugal term
  Eigen::MatrixXd S;           ///< skew coupling int rhoA (Nu'Nv - Nv'Nu): Coriolis, Euler
  Eigen::VectorXd f_u, f_v;    ///< int rhoA N_u', int rhoA N_v' [kg]
  Eigen::VectorXd f_us, f_vs;  ///< int rhoA s N_u', int rhoA s N_v' [kg m]
  Eigen::VectorXd f_psi;       ///< int rhoI N_psi' [kg m^2]
  /// int s^k N_v''^T N_v'' ds for k = 0, 1, 2 (geometric stiffness of an axial
  /// force N(s) = n0 + n1 s + n2 s^2 is n0 G[0] + n1 G[1] + n2 G[2]).
  Eigen::MatrixXd G[3];
};

/// A straight rod [0, L] meshed with n equal elements.
class RodMesh {
 public:
  /// @param L rod length [m], > 0. @param elements element count, >= 1.
  /// @throws std::invalid_argument otherwise.
  RodMesh(const BeamSection& section, double L, int elements);

  int elements() const { return n_; }
  int nodes() const { return n_ + 1; }
  int dofs() const { return 3 * (n_ + 1); }
  double length() const { return L_; }
  const BeamSection& section() const { return element_.section(); }
  const TimoshenkoElement& element() const { return element_; }
  /// Arc length of node i (0-based) [m].
  double node_position(int i) const { return L_ * i / n_; }

  /// Full-space dof index of u, v, psi at 0-based node i.
  static int u(int i) { return 3 * i; }
  static int v(int i) { return 3 * i + 1; }
  static int psi(int i) { return 3 * i + 2; }

  /// Assembles every full-space matrix. @param tip_mass slider mass M4 at
  /// node n+1 [kg], >= 0.
  RodMatrices assemble(MassModel mass, double tip_mass) const;

  /// The shortening of the bent rod's end and the slope behind it, for the
  /// full nodal vector q (dofs() entries; docs/model.md "Slider displacement
  /// to second order").
  struct Shortening {
    double f = 0;          ///< int_0^L v'^2 / 2 ds [m], v' the centre line's slope (shear included)
    double max_slope = 0;  ///< largest |v'| at the element ends and Gauss points [rad]
  };
  /// 3-point Gauss per element with the element's own interpolation: v' is
  /// quadratic in an element, so the integral is exact.
  Shortening foreshortening(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  /// The same for every column of q (a nodal vector per column), one
  /// product per element: f(i) and max_slope(i) are column i's.
  void foreshortening_of_columns(const Eigen::Ref<const Eigen::MatrixXd>& q, Eigen::VectorXd& f,
                                 Eigen::VectorXd& max_slope) const;

 private:
  double L_;
  int n_;
  TimoshenkoElement element_;
  /// v' rows at the 3 Gauss points (first) and the two element ends.
  std::vector<Row6> slope_rows_;
};

/// The independent dofs of a boundary condition and their names
/// (psi_1, u_2, v_2, psi_2, ..., node index from A, 1-based as in docs/model.md).
struct DofMap {
  BoundaryCondition bc;
  std::vector<int> full_index;     ///< full-space index of each independent dof
  std::vector<std::string> names;  ///< "psi_1", "u_2", ...
  int tip_u = -1;                  ///< independent index of u_{n+1} (slider only, else -1)
  int tip_v_full = -1;             ///< full index of v_{n+1} (slider: dependent dof)
  int size() const { return static_cast<int>(full_index.size()); }
  /// Independent index of a dof name, or -1.
  int find(const std::string& name) const;
  /// The full nodal vector (nodal_dofs entries) of independent dofs x:
  /// x at full_index, v_{n+1} = tan_phi u_{n+1} for the slider, zeros else.
  Eigen::VectorXd expand(const Eigen::VectorXd& x, int nodal_dofs, double tan_phi) const;
};

DofMap make_dof_map(const RodMesh& mesh, BoundaryCondition bc);

}  // namespace flexcrank::fe
