#pragma once
/// @file
/// Cross-section and material of a planar Timoshenko beam.

namespace flexcrank::fe {

/// Material and cross-section of a planar Timoshenko beam. The shear modulus
/// is derived here, once: G = E / (2 (1 + nu)).
class BeamSection {
 public:
  /// @param E Young's modulus [Pa], finite and > 0.
  /// @param nu Poisson's ratio [-], in [0, 0.5).
  /// @param kappa Timoshenko shear coefficient [-], in (0, 1].
  /// @param rho density [kg/m^3], finite and > 0.
  /// @param A cross-section area [m^2], finite and > 0.
  /// @param I second moment of area about the bending axis [m^4], finite and > 0.
  /// @throws std::invalid_argument naming the parameter and its value otherwise.
  BeamSection(double E, double nu, double kappa, double rho, double A, double I);

  double E() const { return E_; }
  double nu() const { return nu_; }
  double kappa() const { return kappa_; }
  double rho() const { return rho_; }
  double A() const { return A_; }
  double I() const { return I_; }
  /// Shear modulus E / (2 (1 + nu)) [Pa].
  double G() const { return G_; }
  double EA() const { return E_ * A_; }
  double EI() const { return E_ * I_; }
  /// Shear stiffness kappa G A [N]; +infinity without shear deformation.
  double kGA() const;
  /// False for the Euler-Bernoulli limit (without_shear()).
  bool shear_deformation() const { return shear_; }
  /// The same section with shear deformation switched off: rigid in shear,
  /// the Euler-Bernoulli limit of every element built on it (Phi = 0).
  BeamSection without_shear() const;
  /// Mass per unit length [kg/m].
  double rhoA() const { return rho_ * A_; }
  /// Rotary inertia per unit length [kg m].
  double rhoI() const { return rho_ * I_; }

 private:
  double E_, nu_, kappa_, rho_, A_, I_, G_;
  bool shear_ = true;
};

}  // namespace flexcrank::fe
