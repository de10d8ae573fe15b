#pragma once
/// @file
/// Exact rigid kinematics of the slider-crank (docs/model.md "Mechanism and coordinates").

namespace flexcrank::mechanism {

/// The rigid motion at one crank angle theta, with every derivative taken with
/// respect to theta, i.e. for Omega = 1. At crank speed Omega a k-th time
/// derivative is Omega^k times the value here (theta = Omega t).
struct RigidMotion {
  double theta = 0;  ///< crank angle [rad]
  double phi = 0;    ///< rod angle, L sin(phi) = r sin(theta) [rad]
  double phi1 = 0;   ///< d phi / d theta [-]
  double phi2 = 0;   ///< d^2 phi / d theta^2 [-]
  double tau = 0;    ///< tan(phi), the slider condition's factor [-]
  double tau1 = 0;   ///< d tan(phi) / d theta
  double tau2 = 0;   ///< d^2 tan(phi) / d theta^2
  double a_i = 0;    ///< acceleration of A along e_i, / Omega^2 [m]
  double a_j = 0;    ///< acceleration of A along e_j, / Omega^2 [m]
  double x_B = 0;    ///< rigid slider position r cos(theta) + L cos(phi) [m]
  double x_B2 = 0;   ///< d^2 x_B / d theta^2 [m]
};

/// Slider-crank with crank r and rod L, crank angle theta = Omega t from the
/// +X axis, slider on the +X axis (docs/model.md).
class SliderCrankKinematics {
 public:
  /// @param r crank length [m], @param L rod length [m]: finite, > 0, with
  /// lambda = r / L in (0, 1). @throws std::invalid_argument otherwise.
  SliderCrankKinematics(double r, double L);

  double r() const { return r_; }
  double L() const { return L_; }
  double lambda() const { return r_ / L_; }

  /// Exact rigid motion at crank angle theta.
  RigidMotion exact(double theta) const;

  /// First-order part lambda d/dlambda at lambda = 0 (fixed theta and L) of
  /// every quantity of exact() except theta and x_B, which are returned
  /// exactly. Every such quantity vanishes at lambda = 0, so this is the
  /// whole first-order approximation (docs/model.md "How the rigid motion enters").
  RigidMotion first_order(double theta) const;

 private:
  double r_, L_;
};

}  // namespace flexcrank::mechanism
