#pragma once
/// @file
/// What both Simbody representations of the flexible slider-crank share:
/// the MultibodySystem with the prescribed crank and rod frame,
/// the slider body when the slider has mass, access to the rod's nodal
/// deformation, setting a state from the independent dofs, the slider's
/// displacement D_B and the physical crank torque.
///
/// Representations (pick one with make_slider_crank_system()):
/// - NodeBodySliderCrank: lumped masses as Simbody bodies (node_body_slider_crank.h);
/// - ConsistentSliderCrank: the consistent (or any SPD) mass matrix in
///   mass-orthonormal coordinates (consistent_slider_crank.h).
///
/// The slider, when M4 > 0, is a Simbody body on a Slider mobilizer along
/// Ground's X axis, coupled to the rod end by the constraint
///   x_s = r cos(theta) + (L + u_B) cos(phi) + v_B sin(phi),
/// and its mass is then left out of the rod's matrices (counted once). Its
/// Slider hangs from a massless Slider that carries the rigid slider
/// position x_B(t) (prescribed), so its coordinate is D = x_s - x_B.
///
/// Physical crank torque (docs/model.md "Crank torque"): the generalized force
/// conjugate to the crank angle theta when theta is a coordinate of the
/// model, i.e. the torque a motor must apply to the massless crank,
///   tau = A_theta . F - phi_theta H_A + lambda dg/dtheta,
/// with F the rate of linear momentum of rod and slider (Ground), H_A the
/// moment about A of their inertia forces (rotary inertia included), A_theta
/// = dA/dtheta, g = v_B cos(phi) - u_B sin(phi) the slider-end condition and
/// lambda its Simbody multiplier (Simbody writes M udot + G^T lambda = f). It
/// satisfies tau Omega = dE/dt + dissipation exactly.

#include <memory>
#include <string>

#include <Simbody.h>
#include <Eigen/Core>

#include "flexcrank/mechanism/periodic_model.h"

namespace flexcrank::simbody {

/// perr, pverr, paerr of one rod-end condition for given end motion and rod
/// angle phi with its time derivatives (the constraints use exactly these).
struct ConstraintErrors {
  double perr, pverr, paerr;
};
/// g = v_B cos(phi) - u_B sin(phi) (B on the slider axis).
ConstraintErrors slider_end_errors(double u, double v, double ud, double vd, double udd, double vdd, double phi,
                                   double phi_t, double phi_tt);
/// D - u_B cos(phi) - v_B sin(phi): the slider body at B, D = x_s - x_B(t)
/// its displacement from the rigid slider position (x_s = r cos(theta) +
/// (L + u_B) cos(phi) + v_B sin(phi) with the rigid part taken out);
/// m the rigid motion at theta = Omega t.
ConstraintErrors slider_coupling_errors(const double u[3], const double v[3], const double D[3],
                                        const mechanism::RigidMotion& m, double Omega);

/// Which slider-end constraint to build (node-body only; the carriers always
/// use the custom one).
enum class SliderEndConstraint { custom, point_in_plane };

class SliderCrankSystem {
 public:
  virtual ~SliderCrankSystem();
  SliderCrankSystem(const SliderCrankSystem&) = delete;
  SliderCrankSystem& operator=(const SliderCrankSystem&) = delete;

  SimTK::MultibodySystem& system() { return system_; }
  const SimTK::MultibodySystem& system() const { return system_; }
  const SimTK::SimbodyMatterSubsystem& matter() const { return matter_; }
  /// Holds the rod's force element (the first one this object added).
  const SimTK::GeneralForceSubsystem& forces() const { return forces_; }
  const SimTK::Force& rod_force() const { return forces_.getForce(rod_force_); }
  /// The slider body (M4 > 0 only; its origin is B).
  bool has_slider_body() const { return slider_body_.isValid(); }
  const SimTK::MobilizedBody& slider_body() const { return matter_.getMobilizedBody(slider_body_); }
  const mechanism::PeriodicModel& model() const { return model_; }
  double Omega() const { return Omega_; }
  double period() const { return 2 * SimTK::Pi / Omega_; }
  /// Short name: "node-body (lumped masses as Simbody bodies)" or
  /// "consistent (mass-orthonormal carriers)".
  virtual const char* representation() const = 0;

  /// Initial state: rigid motion at theta = 0, rest deformation, realized
  /// through Velocity. Only for a system this object owns (else
  /// std::logic_error: use rest_state() once the topology is realized).
  const SimTK::State& initial_state() const;
  /// The system's default state set to the rigid motion at time t with rest
  /// deformation, realized through Velocity (topology must be realized).
  SimTK::State rest_state(double t = 0) const;

  /// Nodal deformation over all 3 (n + 1) dofs (u, v, psi per node; docs/model.md
  /// order), its rates, and, when qdd is given (state realized through
  /// Acceleration), its second derivatives.
  virtual void nodal_state(const SimTK::State& s, Eigen::VectorXd& q, Eigen::VectorXd& qd,
                           Eigen::VectorXd* qdd = nullptr) const = 0;
  /// The independent deformation dofs in the order of model().dofs().
  Eigen::VectorXd independent_dofs(const SimTK::State& s) const;
  /// Their time derivatives.
  Eigen::VectorXd independent_rates(const SimTK::State& s) const;

  /// Sets s to time t with independent dofs x and rates xd (the dependent
  /// v_B and, with a slider body, x_s from the constraints, exactly) and
  /// realizes it through Velocity.
  void set_state(SimTK::State& s, double t, const Eigen::VectorXd& x, const Eigen::VectorXd& xd) const;

  /// D_B = u_B / cos(phi) [m] (zero when pinned).
  double slider_displacement(const SimTK::State& s) const;
  /// Physical crank torque [N m] (see the file comment); s realized through
  /// Acceleration. Forces other than the rod's own enter when they are body
  /// forces on the node or slider bodies (gravity, springs: Simbody's rigid-
  /// body forces, subtracted from the inertia forces); extra mobility forces
  /// do not.
  double crank_torque(const SimTK::State& s) const;
  /// Strain energy 1/2 q^T K q [J].
  double strain_energy(const SimTK::State& s) const;
  /// Kinetic energy of rod and slider in Ground [J] (the physical one, not
  /// Simbody's bookkeeping of the carriers).
  virtual double kinetic_energy(const SimTK::State& s) const = 0;
  /// Rayleigh dissipation rate q'^T Cd q' [W].
  double dissipation_rate(const SimTK::State& s) const;

 protected:
  /// Owns its MultibodySystem.
  SliderCrankSystem(const mechanism::PeriodicModel& model, double Omega, const char* who);
  /// Adds itself to a caller's system and subsystems.
  SliderCrankSystem(SimTK::MultibodySystem& system, SimTK::SimbodyMatterSubsystem& matter,
                    SimTK::GeneralForceSubsystem& forces, const mechanism::PeriodicModel& model, double Omega,
                    const char* who);
  /// Adds the massless crank and rod frame with their prescribed motions;
  /// returns the rod frame.
  SimTK::MobilizedBody add_crank_and_rod_frame();
  /// Adds the slider body when M4 > 0 (call once, before the constraints).
  void add_slider_body();
  /// Adds the rod's force element (call once).
  void add_rod_force(SimTK::Force::Custom::Implementation* impl);
  /// Owned system: realizes the topology and sets the initial state; call last.
  void finish();
  /// The entries of a full nodal vector at the independent dofs.
  Eigen::VectorXd independent_part(const Eigen::VectorXd& full) const;
  /// Sets the rod's q and u from full nodal deformation and rates.
  virtual void set_nodal_state(SimTK::State& s, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const = 0;
  /// Rate of linear momentum of the rod alone (Ground, [N]) and moment of its
  /// inertia forces about A ([N m]); s realized through Acceleration.
  virtual void rod_inertia_resultants(const SimTK::State& s, Eigen::Vector2d& F, double& H_A) const = 0;

  const mechanism::PeriodicModel& model_;
  double Omega_;
  bool slider_end_;                                     ///< boundary condition slider (else pinned)
  std::unique_ptr<SimTK::MultibodySystem> own_system_;  ///< null when added to a caller's system
  std::unique_ptr<SimTK::SimbodyMatterSubsystem> own_matter_;
  std::unique_ptr<SimTK::GeneralForceSubsystem> own_forces_;
  SimTK::MultibodySystem& system_;
  SimTK::SimbodyMatterSubsystem& matter_;
  SimTK::GeneralForceSubsystem& forces_;
  SimTK::ForceIndex rod_force_;
  SimTK::MobilizedBodyIndex slider_body_;     ///< invalid when M4 = 0
  SimTK::ConstraintIndex slider_constraint_;  ///< the custom slider-end constraint, if any
  SimTK::State initial_;
};

/// The representation that the model's mass model calls for: lumped ->
/// NodeBodySliderCrank, consistent -> ConsistentSliderCrank; a modally
/// reduced model (either mass model) -> ConsistentSliderCrank on its modal
/// coordinates.
/// @throws std::invalid_argument for Omega <= 0.
std::unique_ptr<SliderCrankSystem> make_slider_crank_system(const mechanism::PeriodicModel& model, double Omega);
/// The system keeps a reference to the model: a temporary would dangle.
std::unique_ptr<SliderCrankSystem> make_slider_crank_system(const mechanism::PeriodicModel&& model,
                                                            double Omega) = delete;

}  // namespace flexcrank::simbody
