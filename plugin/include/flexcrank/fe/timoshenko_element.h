#pragma once
/// @file
/// Two-node planar Timoshenko beam element with the interdependent
/// (shear-locking-free) interpolation.

#include <Eigen/Core>

#include "flexcrank/fe/beam_section.h"

namespace flexcrank::fe {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Row6 = Eigen::Matrix<double, 1, 6>;

/// Shape functions of the element at one point, acting on the element dof
/// vector (u1, v1, psi1, u2, v2, psi2). Derivatives are with respect to the
/// local coordinate x in [0, l] [1/m].
struct ElementShape {
  Row6 Nu, Nv, Npsi;
  Row6 dNu, dNv, dNpsi;
};

/// Inertia integrals of one element (consistent or lumped), in the element's
/// dofs (u1, v1, psi1, u2, v2, psi2). x is the local coordinate from node 1.
struct ElementInertia {
  Mat6 mass;           ///< rhoA (Nu'Nu + Nv'Nv) + rhoI Npsi'Npsi [kg, kg m^2]
  Mat6 translational;  ///< rhoA (Nu'Nu + Nv'Nv): centrifugal softening [kg]
  Mat6 skew;           ///< rhoA (Nu'Nv - Nv'Nu): Coriolis and Euler terms [kg]
  Vec6 f_u, f_v;       ///< rhoA int Nu', rhoA int Nv' [kg]
  Vec6 g_u, g_v;       ///< rhoA int x Nu', rhoA int x Nv' [kg m]
  Vec6 f_psi;          ///< rhoI int Npsi' [kg m^2]
};

/// Timoshenko element of length l. The bending/shear interpolation is the
/// exact static solution of the Timoshenko equations (Friedman & Kosmatka,
/// Comput. Struct. 47 (1993) 473; Fung & Chen 1997, Appendix A, with the two
/// misprints noted in docs/model.md corrected), with Phi = 12 EI / (kappa G A l^2).
class TimoshenkoElement {
 public:
  /// @param length element length [m], finite and > 0.
  /// @throws std::invalid_argument otherwise.
  TimoshenkoElement(const BeamSection& section, double length);

  double length() const { return l_; }
  /// Shear parameter Phi = 12 EI / (kappa G A l^2) [-].
  double Phi() const { return Phi_; }
  const BeamSection& section() const { return section_; }

  /// Shape functions at xi = x / l in [0, 1].
  ElementShape shape(double xi) const;

  /// Stiffness int (EA u'^2 + EI psi'^2 + kappa G A (v' - psi)^2) [N/m, N, N m].
  const Mat6& stiffness() const { return K_; }
  /// Consistent inertia integrals (exact Gauss quadrature).
  const ElementInertia& consistent_inertia() const { return consistent_; }
  /// Lumped inertia: rhoA l / 2 and rhoI l / 2 at each node (docs/model.md).
  const ElementInertia& lumped_inertia() const { return lumped_; }

  /// int (w0 + w1 x + w2 x^2) Nv'^T Nv' dx, the geometric stiffness of an
  /// axial force that is quadratic in the local coordinate x [N] -> [N/m...].
  Mat6 geometric_stiffness(double w0, double w1, double w2) const;

 private:
  BeamSection section_;
  double l_;
  double Phi_;
  Mat6 K_;
  ElementInertia consistent_;
  ElementInertia lumped_;
};

}  // namespace flexcrank::fe
